#include "displaynode/node_agent.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "displaynode/menu/menu_overlay.hpp"
#include "displaynode/reproject/reprojection.hpp"
#include "protocol/codec/frame_decoder.hpp"
#include "displaynode/reproject/screen_drawing.hpp"
#include "views/view_planner.hpp"

namespace hrr::displaynode {

using namespace protocol;
namespace cluster = protocol::cluster;
using Clock = SteadyClock;

namespace {

// The frames a node keeps beyond the one on the screens: as many as a slower node may yet complete of those
// it was sent — its queue at the gateway, the frame it assembles, the two waiting to decode and the one it
// decodes, and one more while the barrier agrees on it — so that the nodes still meet on a frame when one is
// slower than the others (the gateway sends every node the same frames: MpiFanout::frame_begins).
// More than 63 could never be agreed on: the agreement's window is 64 frames (frame_agreement.hpp).
std::size_t frames_ahead(const config::ClusterConfig& c) { return std::min<std::size_t>(std::size_t(c.gateway.node_queue_frames) + 5, 63); }

std::uint8_t channel(double v) { return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255)); }
std::uint64_t realtime_ns() {
    return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}
// The reprojecting methods; `asis` where it cannot be shown (a cube layout) is `adaptive`.
Splat splat_of(config::Reprojection mode) {
    switch (mode) {
        case config::Reprojection::points: return Splat::point;
        case config::Reprojection::mesh: return Splat::mesh;
        case config::Reprojection::mesh_holes: return Splat::mesh_holes;
        case config::Reprojection::asis:
        case config::Reprojection::adaptive: break;
    }
    return Splat::adaptive;
}
}  // namespace

NodeAgent::NodeAgent(const config::ClusterConfig& config, int rank, NodeLink& link, SwapBarrier& barrier, Presenter& presenter, ThreadPool& pool,
                     EyeReprojection& reprojection, NowFunction now)
    : config_(config),
      rank_(rank),
      now_(std::move(now)),
      screens_config_(config),
      reprojection_(reprojection),
      pool_(pool),
      link_(link),
      barrier_(barrier),
      presenter_(presenter),
      store_(pool, frames_ahead(config)),
      background_{channel(config.display.background[0]), channel(config.display.background[1]), channel(config.display.background[2]), 255},
      last_report_(now_()) {
    const auto by_view = views::screens_by_view_id(config);
    for (std::size_t i = 0; i < config.screens.size(); ++i) {
        const auto& s = config.screens[i];
        if (s.node != rank) continue;
        Screen screen{s.name, s.size, {}, {}, {}, {}};
        for (std::size_t v = 0; v < by_view.size(); ++v)
            if (by_view[v] == int(i)) screen.view_ids.push_back(std::uint16_t(v));
        // Both eyes of a stereo screen side by side, each at the screen's size (a quad-buffered window shows each in its own buffer).
        const int width = s.eye == config::Eye::stereo ? 2 * s.size[0] : s.size[0];
        screen.image = Image<Rgba8>(width, s.size[1], background_);
        screens_.push_back(std::move(screen));
    }
    screens_config_.views.layout = config::Layout::screens;
    screens_config_.views.guard_band = 0;  // a screen's target is the screen itself: the remote's band is only a source
    screens_config_.scene.to_room = math::identity();  // each tick's model places the scene (the running scene.to_room, flown)
    if (!config.display.swap_log.empty()) swap_log_.emplace(config.display.swap_log, rank);
    std::vector<std::string> unloaded;
    local_ = LocalLayer::from_config(config, &unloaded);
    for (const std::string& why : unloaded) spdlog::error("rank {}: local_content left out: {}", rank, why);
    if (!local_.empty()) spdlog::info("rank {}: local content: {} triangles", rank, local_.triangle_count());
    if (config.display.menu && menu_texture_.font_problem()) spdlog::error("rank {}: the wand's menu: {}", rank, *menu_texture_.font_problem());
    const auto mode = config.display.reprojection;
    if (!local_.empty() && mode == config::Reprojection::asis)
        spdlog::warn("rank {}: 'asis' shows the remote's image alone: local content and the menu are drawn with a reprojecting method",
                     rank);
    if (mode == config::Reprojection::asis && config.views.layout != config::Layout::screens)
        spdlog::warn("rank {}: 'asis' shows a screen's own view, which only the 'screens' layout has: 'adaptive' is drawn instead", rank);
}

void NodeAgent::run(std::chrono::seconds give_up, const std::atomic<bool>* signalled) {
    auto last_message = now_();
    std::optional<Clock::time_point> signal_deadline;
    while (now_() - last_message < give_up) {
        if (signalled && *signalled && !signal_deadline) signal_deadline = now_() + std::chrono::seconds(5);
        if (signal_deadline && now_() > *signal_deadline) {
            spdlog::warn("rank {}: signalled, and no stop from the gateway within 5 s: stopping", rank_);
            return;
        }
        const Step done = step(std::chrono::milliseconds(100));
        if (done == Step::stop) return;
        if (done == Step::message) last_message = now_();
    }
    spdlog::error("rank {}: nothing from the gateway for {} s: stopping", rank_, give_up.count());
}

NodeAgent::Step NodeAgent::step(std::chrono::milliseconds wait) {
    link_.poll();
    absorb_decoded();
    auto got = link_.receive(wait);
    if (auto* error = std::get_if<ProtocolError>(&got)) {
        ++figures_.errors;
        spdlog::warn("rank {}: from the gateway: {}", rank_, error->text);
        return Step::error;
    }
    auto* m = std::get_if<cluster::ClusterMessage>(&got);
    if (!m) return Step::nothing;
    if (std::holds_alternative<cluster::Stop>(*m)) {
        link_.finish();
        return Step::stop;
    }
    if (auto* v = std::get_if<cluster::FrameViews>(m)) store_.on_views(*v);
    else if (auto* t = std::get_if<cluster::FrameTile>(m)) store_.on_tile(std::move(*t));
    else if (auto* k = std::get_if<cluster::FrameMark>(m)) {
        std::string why;
        if (auto marked = store_.take_marked(*k, &why)) decoder_.submit(std::move(*marked));
        else spdlog::warn("rank {}: frame {} not shown: {}", rank_, k->frame, why);
    } else if (auto* tick = std::get_if<cluster::PoseTick>(m)) {
        on_tick(*tick);
    }
    return Step::message;
}

void NodeAgent::absorb_decoded() {
    for (DecodeThread::Result& r : decoder_.take_done()) {
        if (r.frame) {
            reprojection_.prepare(r.frame);  // the GPU's upload begins now, not once the nodes agree on it
            store_.add_decoded(std::move(r.frame));
        } else {
            store_.count_lost();
            spdlog::warn("rank {}: frame {} not shown: {}", rank_, r.number, r.error);
        }
    }
    const auto dropped = decoder_.take_dropped();
    if (dropped.lost) store_.count_lost(dropped.lost);
    if (dropped.folded + dropped.lost)
        spdlog::debug("rank {}: {} frame(s) skipped, newer ones coming while it decoded ({} lost)", rank_, dropped.folded + dropped.lost,
                      dropped.lost);
}

void NodeAgent::on_tick(const cluster::PoseTick& tick) {
    absorb_decoded();  // a frame decoded since the last message counts in this tick's agreement
    // The barrier keeps the swaps in lockstep and says which frame every node has complete: shown from the next tick.
    // Rounds are counted in ticks: a node that missed ticks (the gateway sends a slow node only its newest)
    // arrives once for each, so its k-th arrival still meets every other node's k-th; and first, before it
    // draws, so that it draws the frame those rounds agreed on, as the others did at the tick before this one.
    const auto timeout = std::chrono::milliseconds(config_.display.swap_timeout_ms);
    for (std::uint64_t missed = last_tick_ + 1; missed < tick.tick && missed <= last_tick_ + max_rounds_behind; ++missed) {
        const auto r = barrier_.arrive(window_of(store_.complete_numbers()), timeout);
        if (r && r->this_node_late) ++figures_.late_swaps;
        if (r) take_agreed(*r);
    }
    last_tick_ = std::max(last_tick_, tick.tick);
    const auto now = now_();  // after those rounds, which may have waited
    ++figures_.ticks;
    if (tick.flags & cluster::tick_flag::link_up) link_down_since_.reset();
    else if (!link_down_since_) link_down_since_ = now;
    const bool link_down_long =
        link_down_since_ && std::chrono::duration<double>(now - *link_down_since_).count() >= config_.display.link_indicator_s;
    const auto drawing = now_();
    screens_config_.display.eye_separation_m = tick.eye_separation_m;  // the running one: SIGHUP or POST may change it
    // The same pose, frame, mark and eyes as the images already drawn: they are presented again as they are
    // (a still head costs the node no drawing between the remote's frames).
    const DrawnFor wanted{tick.head,       current_ ? current_->number : 0, link_down_long, tick.eye_separation_m, tick.model,
                          tick.clip_plane, wand_of(tick), tick.menu};
    // The hole fraction is a figure of the report, about once a second: measured on the tick before it only,
    // and then once more if the images shown were drawn without it, so it never describes older ones.
    const bool report_due = std::chrono::duration<double>(now - last_report_).count() >= 1.0;
    const bool redraw = drawn_for_ != wanted || (report_due && !holes_measured_);
    // Motion the user made (the head, the scene flown, the wand's ray): its swap ends a motion_to_photon_ms sample.
    const bool moved = !drawn_for_ || drawn_for_->head != wanted.head || drawn_for_->model != wanted.model || drawn_for_->wand != wanted.wand;
    if (redraw) {
        draw(tick, link_down_long, report_due);
        holes_measured_ = report_due;
        drawn_for_ = wanted;
        figures_.draw_ms = std::chrono::duration<double, std::milli>(now_() - drawing).count();
    } else {
        ++figures_.redraws_skipped;
    }

    const auto round = barrier_.arrive(window_of(store_.complete_numbers()), timeout);
    if (round && round->this_node_late) ++figures_.late_swaps;
    for (const Screen& s : screens_) presenter_.present(s.name, s.image.view(), redraw);
    ++figures_.swaps;
    if (swap_log_) {
        try {
            swap_log_->swapped(figures_.swaps, tick.tick, figures_.presented_frame, figures_.presented_timestep, realtime_ns());
        } catch (const std::exception& e) {  // a full disk ends the log, not the node
            spdlog::error("rank {}: swap log: {}; no more swaps are logged", rank_, e.what());
            swap_log_.reset();
        }
    }
    if (moved) link_.swapped({std::uint32_t(rank_), tick.tick});
    if (round) take_agreed(*round);
    report(now);
}

std::optional<math::Mat4> NodeAgent::wand_of(const cluster::PoseTick& tick) const {
    if (!config_.display.wand_ray || !(tick.flags & cluster::tick_flag::wand_tracked)) return std::nullopt;
    return tick.wand;
}

void NodeAgent::take_agreed(const SwapRound& round) {
    // A round some node was late for switches no screen: the nodes that gave up waiting have no answer.
    if (round.late) return;
    if (const auto agreed = newest_common(round.frames); agreed && (!current_ || current_->number != *agreed))
        if (auto frame = store_.frame(*agreed)) {
            previous_ = std::move(current_);
            current_ = std::move(frame);
            store_.pin(*agreed);
        }
}

void NodeAgent::draw(const cluster::PoseTick& tick, bool link_down_long, bool measure_holes) {
    const math::Mat4& head = tick.head;
    // The frame says how it was planned (a layout may change while the job runs): `asis` needs each screen's own view.
    const bool asis = config_.display.reprojection == config::Reprojection::asis && (!current_ || current_->screen_views);
    std::vector<views::PlannedView> eye_views;
    // The tick's model (N · scene.to_room): a frame rendered for another is reprojected to this one, as for a moved head.
    if (!asis) eye_views = views::plan_views(screens_config_, views::HeadPose{head}, tick.model).views;
    double holes = 0;
    for (Screen& s : screens_) {
        auto view_of = [&](std::size_t eye) -> const DecodedView* {
            return current_ && eye < s.view_ids.size() ? current_->view(s.view_ids[eye]) : nullptr;
        };
        auto eye_view = [&](std::size_t eye) -> const protocol::ViewSpec* {
            for (const auto& v : eye_views)
                if (eye < s.view_ids.size() && v.spec.view_id == s.view_ids[eye]) return &v.spec;
            return nullptr;  // the eye is on or behind the screen's plane: nothing to see
        };
        const int eyes = int(s.view_ids.size());
        for (int eye = 0; eye < eyes; ++eye) {
            const int x0 = eyes == 2 ? eye * (s.image.width() / 2) : 0;
            const int width = eyes == 2 ? (eye == 0 ? s.image.width() / 2 : s.image.width() - s.image.width() / 2) : s.image.width();
            const auto out = s.image.view().sub(x0, 0, width, s.image.height());
            if (asis) {
                const DecodedView* own = view_of(std::size_t(eye));
                const std::span<const DecodedView* const> views = own ? std::span<const DecodedView* const>(&own, 1) : std::span<const DecodedView* const>();
                reprojection_.draw_asis({current_, views, splat_of(config_.display.reprojection), background_, nullptr}, out);
            } else if (const auto* spec = eye_view(std::size_t(eye))) {
                reproject_eye(s, *spec, tick, out);
                if (measure_holes) holes += hole_fraction(s.depth.view(), spec->depth_convention) / double(eyes * int(screens_.size()));
            } else {
                draw_asis(nullptr, out, background_);
            }
        }
        if (link_down_long) draw_link_down_mark(s.image.view());
    }
    if (measure_holes) figures_.hole_fraction = holes;
    figures_.presented_frame = current_ ? current_->number : 0;
    figures_.presented_timestep = current_ ? current_->timestep : -1;
}

void NodeAgent::reproject_eye(Screen& screen, const protocol::ViewSpec& eye_view, const cluster::PoseTick& tick, ImageView<Rgba8> out) {
    // The screen's own off-axis projection for this eye, at the views' resolution (views.scale of the
    // screen's), so a point's size is counted in the remote's pixels; then scaled to the screen.
    const int width = eye_view.width, height = eye_view.height;
    Image<float>& depth = screen.depth;
    if (depth.width() != width || depth.height() != height) depth = Image<float>(width, height);
    // views.scale 1 (the default): straight into the screen's image, no copy of 10 MB a 1600² eye.
    const bool direct = out.width == width && out.height == height;
    if (!direct && (screen.reprojected.width() != width || screen.reprojected.height() != height))
        screen.reprojected = Image<Rgba8>(width, height);
    ReprojectionTarget target{direct ? out : screen.reprojected.view(), depth.view(), eye_view};
    // The remote's background is transparent (CONFIG.md §2): display.background shows, and never moves.
    // `screens`: the screen's own view of this eye; cube layouts: every face (each point lands where it lands).
    auto views_for_eye = [&](const DecodedFrame* frame, std::vector<const DecodedView*>& into) {
        into.clear();
        if (frame)
            for (const DecodedView& v : frame->views)
                if (!frame->screen_views || v.view.spec.view_id == eye_view.view_id) into.push_back(&v);
    };
    views_for_eye(current_.get(), eye_views_);
    views_for_eye(previous_.get(), older_views_);
    // The local layer after the views, the nearer of remote and local winning, in this eye's own depth.
    const auto wand = wand_of(tick);
    reprojection_.draw({current_, eye_views_, splat_of(config_.display.reprojection), background_, local_.empty(wand) ? nullptr : &local_,
                        tick.clip_plane, wand, older_views_},
                       target);
    if (!direct) scale_nearest(screen.reprojected.view(), out);
    // The menu over all, at the screen's resolution, whatever views.scale drew the rest at.
    if (tick.menu) draw_menu(out, eye_view, *tick.menu, menu_texture_.image_for(*tick.menu));
}

// About once a second, what the gateway's /status shows of this node.
void NodeAgent::report(Clock::time_point now) {
    const double seconds = std::chrono::duration<double>(now - last_report_).count();
    // A frame lost here is said at once, not within the second: the gateway sends the next frame whole, and
    // until then every frame with UNCHANGED tiles is refused here and holds the other nodes back.
    const bool lost_more = store_.counters().frames_lost != lost_reported_;
    if (seconds < 1.0 && !lost_more) return;
    lost_reported_ = store_.counters().frames_lost;
    const bool due = seconds >= 1.0;
    if (due) {  // the rate over a second or more, never over the few ticks before such a word
        figures_.local_fps = double(figures_.swaps - swaps_at_report_) / seconds;
        swaps_at_report_ = figures_.swaps;
        last_report_ = now;
    }
    FrameStoreHeld held = store_.held();
    const FrameStoreHeld decoding = decoder_.held();
    held.frames += decoding.frames;
    held.bytes += decoding.bytes;
    if (previous_ && !store_.frame(previous_->number)) {  // kept here to fill holes once the store let it go
        ++held.frames;
        for (const DecodedView& v : previous_->views)
            held.bytes += std::uint64_t(v.color.width()) * std::uint64_t(v.color.height()) * (sizeof(Rgba8) + sizeof(float));
    }
    link_.report(cluster::NodeStats{std::uint32_t(rank_), figures_.local_fps, figures_.swaps, figures_.presented_frame, figures_.late_swaps,
                                    figures_.draw_ms, std::clamp(figures_.hole_fraction, 0.0, 1.0), std::uint32_t(held.frames), held.bytes,
                                    store_.counters().frames_lost});
    // The gateway keeps the last images it got: screens that show what they showed then are not copied and
    // encoded again (a still head over a still scene costs the node no PNG every 2 s).
    if (due && link_.wants_images(now) && drawn_for_ != offered_for_) {
        std::vector<ScreenShot> shots;
        for (const Screen& s : screens_) shots.push_back({s.name, s.image});
        link_.offer_images(std::move(shots), now);
        offered_for_ = drawn_for_;
        ++figures_.image_rounds;
    }
}

}  // namespace hrr::displaynode
