#include "gateway/request_loop.hpp"

#include "gateway/codec_settings.hpp"
#include "views/view_planner.hpp"

namespace hrr::gateway {

namespace tick_flag = protocol::cluster::tick_flag;

RequestLoop::RequestLoop(const config::ClusterConfig& planned, Clock::time_point start)
    : planned_(planned),
      tracker_(planned.tracking, planned.interaction, start),
      policy_({planned.remote.in_flight_auto() ? InFlightTarget::at_start : planned.remote.requests_in_flight, std::chrono::milliseconds(planned.remote.timeout_ms), planned.tracking.min_move_m,
               planned.tracking.min_turn_deg}),
      navigation_(planned.interaction),
      wand_outputs_(planned.interaction, planned.tracking.min_move_m, planned.tracking.min_turn_deg),
      refresh_(planned.views.refresh, start),
      timestep_(planned.scene.timestep),
      playing_(planned.scene.play_fps > 0),
      play_from_(std::max(0, planned.scene.timestep)) {}

void RequestLoop::replan(const config::ClusterConfig& planned) {
    if (planned.scene.timestep != planned_.scene.timestep || planned.scene.play_fps != planned_.scene.play_fps) {
        timestep_ = planned.scene.timestep;
        playing_ = planned.scene.play_fps > 0;
        play_from_ = std::max(0, timestep_);
        play_started_.reset();
    }
    // CONFIG.md §4a: a new scene.to_room starts navigation over.
    if (planned.scene.to_room != planned_.scene.to_room) navigation_.reset();
    refresh_.configure(planned.views.refresh);
    if (!planned.remote.in_flight_auto()) policy_.limit_in_flight(planned.remote.requests_in_flight);
    planned_ = planned;
    ++changes_;
}

bool RequestLoop::on_tracking_datagram(std::string_view datagram, std::string_view source, Clock::time_point now, std::string* why) {
    const bool used = tracker_.on_datagram(datagram, source, now, why);
    // Where motion_to_photon_ms begins: a datagram that moved the head or the wand (a repeat moves nothing).
    if (used && tracker_.last_datagram_moved() && arrivals_.size() < max_arrivals) arrivals_.push_back(now);
    return used;
}

void RequestLoop::link_up() {
    policy_.link_reset();
    wand_outputs_.link_up();
    if (!planned_.remote.in_flight_auto()) return;
    in_flight_target_.reset();
    policy_.limit_in_flight(InFlightTarget::at_start);
    policy_.pace(in_flight_target_.spacing());
}

void RequestLoop::reset_navigation() { navigation_.reset(); }

namespace {
// The head as the scene sees it: what moves relative to the scene, by walking or by flying, asks anew.
views::HeadPose relative_to_scene(const views::HeadPose& head, const math::Mat4& navigation) {
    const auto inverse = math::inverse(navigation);
    return {inverse ? math::multiply(*inverse, head.head_to_room) : head.head_to_room};
}
}  // namespace

void RequestLoop::animation_info(std::uint32_t timestep_count, std::int32_t current) {
    timestep_count_ = std::max<std::uint32_t>(1, timestep_count);
    if (current >= 0) remote_current_ = current;
}

void RequestLoop::play() {
    if (playing_) return;
    playing_ = true;
    play_from_ = timestep_ >= 0 ? timestep_ : remote_current_;  // from what is shown
    play_started_.reset();
}

void RequestLoop::pause() { playing_ = false; }

void RequestLoop::step_timesteps(int by) {
    const auto count = std::int64_t(timestep_count_);
    const std::int64_t from = timestep_ >= 0 ? timestep_ : remote_current_;  // −1 asks for the remote's current: step from it
    timestep_ = std::int32_t(((from + by) % count + count) % count);
    play_from_ = timestep_;
    play_started_.reset();
    ++changes_;
}

RequestLoop::Tick RequestLoop::tick(Clock::time_point now, bool link_up, const FrameSink::Intake& intake) {
    head_ = tracker_.head(now);
    wand_ = tracker_.wand(now);
    const double dt = last_tick_at_ ? std::chrono::duration<double>(now - *last_tick_at_).count() : 0.0;
    last_tick_at_ = now;
    navigation_.step(dt, views::eyes_of(head_, planned_.tracking.eye_offset_m, planned_.display.eye_separation_m).middle, wand_);
    const math::Mat4& n = navigation_.transform();
    Tick out;
    out.pose = {++tick_id_,
                std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count()),
                head_.head_to_room,
                planned_.display.eye_separation_m,
                std::uint8_t((link_up ? tick_flag::link_up : 0) | (tracker_.stale(now) ? tick_flag::pose_stale : 0) |
                             (wand_.tracked ? tick_flag::wand_tracked : 0)),
                model(),
                wand_.pointer_to_room};
    // Motion a screen shows: the head, N, or the wand's ray (drawn while it is tracked).
    const std::optional<math::Mat4> drawn_wand = wand_.tracked ? std::optional<math::Mat4>(wand_.pointer_to_room) : std::nullopt;
    if (out.pose.head != last_head_ || out.pose.model != last_model_ || drawn_wand != last_wand_) out.moved_by = std::move(arrivals_);
    arrivals_.clear();
    last_head_ = out.pose.head;
    last_model_ = out.pose.model;
    last_wand_ = drawn_wand;
    const views::HeadPose seen_by_scene = relative_to_scene(head_, n);
    if (link_up) {
        auto wand_says = wand_outputs_.tick(wand_, model());
        out.pointer = wand_says.pointer;
        out.cut = wand_says.clip_plane;
    }
    step_timestep(now);
    if (intake.frames_refused != frames_refused_) {
        frames_refused_ = intake.frames_refused;
        policy_.request_again();
    }
    const bool news = policy_.has_news(seen_by_scene, changes_);
    if (news) out.codecs_back = refresh_.changed(now);
    const bool due = link_up && policy_.should_request(seen_by_scene, changes_, now);
    // A refresh not answered within remote.timeout_ms is asked again as an ordinary request: its chain gives way.
    if (due && !news && refresh_.chain_in_force()) out.codecs_back = refresh_.changed(now);
    // A frame the nodes could not take would be rendered and sent for nothing: asked for once they can.
    // Counted a tick at a time, so that a node that never drains shows as a count that grows.
    if (due && !intake.can_take_frame) ++ticks_held_;
    if (due && intake.can_take_frame) {
        protocol::ViewRequest request;
        for (const views::PlannedView& v : views::plan_views(planned_, head_, n).views) request.views.push_back(v.spec);
        issue(request, seen_by_scene, now, out.pose.sent_ns, planned_.views.scale);
        if (!request.views.empty()) out.request = std::move(request);
    } else if (!news && link_up && intake.can_take_frame && policy_.in_flight() == 0 && refresh_.on()) {
        refresh_views(now, n, seen_by_scene, out);
    }
    return out;
}

void RequestLoop::refresh_views(Clock::time_point now, const math::Mat4& n, const views::HeadPose& seen_by_scene, Tick& out) {
    config::ClusterConfig full = planned_;
    full.views.scale = 1;  // CONFIG.md: at scale 1, whatever codecs.auto or the file chose
    protocol::ViewRequest request;
    std::uint64_t raw_bytes = 0;
    for (const views::PlannedView& v : views::plan_views(full, head_, n).views) {
        request.views.push_back(v.spec);
        raw_bytes += std::uint64_t{v.spec.width} * v.spec.height * 8;  // RGBA8 and a 32-bit depth
    }
    if (request.views.empty() || refresh_.due(now, raw_bytes) != RefreshPolicy::Due::refresh) return;
    out.codecs_first = refresh_.codecs(codec_settings(planned_.codecs));
    issue(request, seen_by_scene, now, out.pose.sent_ns, 1.0);
    refresh_.sent(request.request_id);
    out.request = std::move(request);
}

void RequestLoop::issue(protocol::ViewRequest& request, const views::HeadPose& seen_by_scene, Clock::time_point now,
                        std::uint64_t client_time_ns, double scale) {
    request.request_id = policy_.sent(seen_by_scene, changes_, now);
    request.client_time_ns = client_time_ns;
    request.timestep = timestep_;
    request_shapes_.push_back({request.request_id, planned_.views.layout, scale});
    if (request_shapes_.size() > 2 * InFlightTarget::most) request_shapes_.pop_front();  // more than can be in flight
}

void RequestLoop::step_timestep(Clock::time_point now) {
    // Playing: the remote's timesteps one after another, one request each (a timestep is a change).
    if (!playing_ || timestep_count_ < 2) return;
    if (!play_started_) play_started_ = now;
    const double rate = planned_.scene.play_fps > 0 ? planned_.scene.play_fps : 2.0;
    const double elapsed = std::chrono::duration<double>(now - *play_started_).count();
    const auto step = std::int32_t((play_from_ + std::int64_t(elapsed * rate)) % timestep_count_);
    if (step != timestep_) {
        timestep_ = step;
        ++changes_;
    }
}

void RequestLoop::frame_measured(double render_s, double encode_s, double transfer_s, std::optional<double> rtt_s) {
    if (!planned_.remote.in_flight_auto()) return;
    in_flight_target_.frame(render_s, encode_s, transfer_s);
    if (rtt_s) in_flight_target_.round_trip(*rtt_s);
    policy_.limit_in_flight(in_flight_target_.target());
    policy_.pace(in_flight_target_.spacing());
}

RequestShape RequestLoop::shape_of(std::uint64_t request_id) const {
    for (const RequestShape& r : request_shapes_)
        if (r.id == request_id) return r;
    return {request_id, planned_.views.layout, planned_.views.scale};  // a frame the remote made of its own accord: as things run now
}

RequestLoop::Counters RequestLoop::counters() const {
    return {tick_id_, policy_.requested(), policy_.spoiled(), policy_.timed_out(), ticks_held_, policy_.in_flight(), policy_.in_flight_limit(),
            tracker_.counters()};
}

}  // namespace hrr::gateway
