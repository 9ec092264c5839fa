#include "gateway/gateway_core.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <numeric>

#include "views/head_pose.hpp"
#include "views/view_planner.hpp"

namespace hrr::gateway {

using namespace protocol;

namespace {
constexpr const char* clip_plane_name = "clip_plane";  // PROTOCOL.md: the parameter every reference server offers
// codecs.auto's model of the pace: with "auto" the requests in flight cover the round trip (InFlightTarget), up to its bound.
int in_flight_for_codecs(const config::ClusterConfig& c) {
    return c.remote.in_flight_auto() ? InFlightTarget::most : c.remote.requests_in_flight;
}
}  // namespace

GatewayCore::GatewayCore(boost::asio::io_context& io, const config::ClusterConfig& config, FrameSink& sink, protocol::TimerService& timers,
                         MotionToPhoton* motion)
    : io_(io),
      config_(config),
      timers_(timers),
      now_([&timers] { return timers.now(); }),
      sink_(sink),
      motion_(motion),
      started_(now_()),
      settings_(running_settings_of(config)),
      planned_(config),
      auto_codecs_([this] { return link_ ? link_->counters().bytes_in : 0; }, now_),
      requests_(config, started_),
      menu_(config.interaction, config.display.menu),
      frames_(planned_, sink, config.gateway.tiles),
      tick_timer_(timers.make_timer(io.get_executor())) {
    frames_.set_observer(&auto_codecs_);
    auto_codecs_.restart(settings_.codecs, settings_.views, in_flight_for_codecs(config_));
    plan();
    requests_.replan(planned_);
    stats_.layout = settings_.views.layout;
}

GatewayCore::~GatewayCore() { guard_.revoke(); }

void GatewayCore::plan() {
    planned_ = with_settings(config_, settings_);
    planned_.codecs = auto_codecs_.codecs(settings_.codecs);
    planned_.views = auto_codecs_.views(settings_.views);
}

void GatewayCore::send_codec_settings() {
    if (link_ && link_->up()) link_->send(codec_settings(planned_.codecs));
}

void GatewayCore::start() {
    link_ = std::make_unique<RemoteLink>(io_, config_.remote,
                                         RemoteLink::Handlers{guard_.wrap([this] { on_link_up(); }),
                                                              guard_.wrap([this](Message&& m) { on_message(std::move(m)); }),
                                                              guard_.wrap([this](const CloseReason&) { on_link_down(); })},
                                         timers_);
    link_->start();
    arm_tick();
}

void GatewayCore::stop() {
    tick_timer_->cancel();
    if (link_) link_->stop();
}

void GatewayCore::arm_tick() {
    tick_timer_->expires_after(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config_.display.rate_hz)));
    tick_timer_->async_wait(guard_.wrap([this](const boost::system::error_code& ec) {
        if (ec) return;
        tick();
        arm_tick();
    }));
}

void GatewayCore::on_tracking_datagram(std::string_view datagram, std::string_view source) {
    std::string why;
    if (!requests_.on_tracking_datagram(datagram, source, now_(), &why) && !why.empty()) spdlog::debug("tracking datagram not used: {}", why);
}

void GatewayCore::on_link_up() {
    requests_.link_up();
    parameters_.link_up();
    variants_.clear();  // announced again by this server
    lights_.link_up();
    send_codec_settings();
    for (const std::string& name : settings_.scene.hide) link_->send(Variant{name, false});
    if (settings_.scene.timestep >= 0) link_->send(Animation{settings_.scene.timestep});
    tick();  // the current request goes out at once
}

std::string GatewayCore::apply_settings(const RunningSettings& next) {
    std::vector<std::string> changed;
    const bool up = link_ && link_->up();
    const RunningSettings was = settings_;
    const config::CodecConfig& wanted = next.codecs;
    // While codecs.auto runs, its chain and scale stand in for the file's: a reload that changes
    // nothing else changes nothing, and one that changes codecs.auto's own keys starts it over.
    const bool auto_changed = wanted.automatic != was.codecs.automatic || wanted.auto_min_scale != was.codecs.auto_min_scale ||
                              wanted.auto_target_hz != was.codecs.auto_target_hz || wanted.auto_lossy_color != was.codecs.auto_lossy_color ||
                              (wanted.automatic && next.views.layout != was.views.layout);
    const config::ClusterConfig before = planned_;
    settings_ = next;
    if (auto_changed) auto_codecs_.restart(settings_.codecs, settings_.views, in_flight_for_codecs(config_));
    plan();
    const bool codecs_changed = codec_settings(planned_.codecs) != codec_settings(before.codecs) || auto_changed;
    if (codecs_changed) changed.push_back("codecs");
    if (next.scene.hide != was.scene.hide) {
        changed.push_back("scene.hide");
        if (up) {
            for (const std::string& name : was.scene.hide)
                if (std::find(next.scene.hide.begin(), next.scene.hide.end(), name) == next.scene.hide.end()) link_->send(Variant{name, true});
            for (const std::string& name : next.scene.hide)
                if (std::find(was.scene.hide.begin(), was.scene.hide.end(), name) == was.scene.hide.end()) link_->send(Variant{name, false});
        }
    }
    if (next.scene.timestep != was.scene.timestep || next.scene.play_fps != was.scene.play_fps) {
        changed.push_back("scene timestep");
        if (up && next.scene.timestep >= 0) link_->send(Animation{next.scene.timestep});
    }
    if (next.scene.to_room != was.scene.to_room) changed.push_back("scene.to_room");
    // CONFIG.md §4a: any POST naming scene.to_room starts navigation over, its value changed or not.
    if (std::find(next.named.begin(), next.named.end(), "/scene/to_room") != next.named.end()) {
        requests_.reset_navigation();
        if (next.scene.to_room == was.scene.to_room) changed.push_back("navigation reset");
    }
    constexpr std::string_view named_parameter = "/scene/parameters/";
    for (const std::string& pointer : next.named)
        if (pointer.starts_with(named_parameter))
            if (auto p = parameters_.named_by_operator(pointer.substr(named_parameter.size()), next.scene.parameters)) {
                if (up) link_->send(*p);
                changed.push_back("scene.parameters (over the wand's)");
            }
    if (next.scene.parameters != was.scene.parameters) {
        changed.push_back("scene.parameters");
        // Judged whatever the link's state: a setting the operator changed or removed is newer than the wand's.
        const auto set = parameters_.changed(was.scene.parameters, next.scene.parameters);
        if (up)
            for (const Parameter& p : set) link_->send(p);
    }
    if (next.scene.lights != was.scene.lights) changed.push_back("scene.lights");  // sent before the next request
    if (!(planned_.views == before.views)) changed.push_back("views");
    if (codecs_changed) send_codec_settings();
    if (next.eye_separation_m != was.eye_separation_m) changed.push_back("display.eye_separation_m");
    if (next.tiles != was.tiles) {
        changed.push_back("gateway.tiles");
        frames_.set_tile_handling(next.tiles);
    }
    if (changed.empty()) return "nothing";
    requests_.replan(planned_);  // the next request asks with the new settings, though the head stood still
    std::string text;
    for (const std::string& c : changed) text += (text.empty() ? "" : ", ") + c;
    return text;
}

std::vector<std::string> GatewayCore::settings_problems(const RunningSettings& next) const {
    return parameters_.problems(settings_.scene.parameters, next.scene.parameters);
}

std::string GatewayCore::act(std::string_view action) {
    if (action == "reset_navigation") requests_.reset_navigation();
    else if (action == "play") requests_.play();
    else if (action == "pause") requests_.pause();
    else if (action == "next") requests_.step_timesteps(1);
    else if (action == "previous") requests_.step_timesteps(-1);
    else if (action == "refresh") {
        if (!requests_.refresh().on()) return "views.refresh is false: there is no lossless refresh to ask for";
        requests_.refresh().request_now();
    } else return "unknown action '" + std::string(action.substr(0, 64)) + "' (refresh, play, pause, next, previous, reset_navigation)";
    publish_stats();
    return {};
}

void GatewayCore::on_link_down() {
    auto_codecs_.frame_lost();
    const auto cut = frames_.link_lost();
    publish_stats();
    if (cut) sink_.frame_cut_off(*cut);
}

void GatewayCore::tick() {
    const auto now = now_();
    auto t = requests_.tick(now, link_ && link_->up(), sink_.intake());
    if (t.codecs_back) send_codec_settings();  // a refresh's lossless chain gives way at the first change
    if (t.codecs_first && link_ && link_->up()) link_->send(*t.codecs_first);
    if (t.cut)
        if (auto p = parameters_.set_by_wand(clip_plane_name, {config::ParameterSetting::Shape::plane, *t.cut})) {
            link_->send(*p);
            requests_.cut_taken(*t.cut);
            requests_.ask_again();  // asked for at the next tick, with the plane in force
        }
    if (t.pointer) link_->send(*t.pointer);
    // The nodes hide what the plane cuts away at once; the remote's frame with the cut follows.
    if (parameters_.offers_plane(clip_plane_name))
        if (const auto plane = parameters_.wanted(clip_plane_name, settings_.scene.parameters))
            t.pose.clip_plane = plane_in_room(plane->value, requests_.model());
    menu_tick(t.pose);
    if (motion_) motion_->ticked(t.pose.tick, t.moved_by);  // before any node can swap it
    sink_.pose_tick(t.pose);
    if (t.request) {
        // PROTOCOL.md: a request is rendered with the lights in force when it arrives.
        const auto eyes = views::eyes_of(requests_.head(), config_.tracking.eye_offset_m, settings_.eye_separation_m);
        if (auto lights = lights_.before_request(settings_.scene.lights, eyes.middle)) link_->send(std::move(*lights));
        link_->send(std::move(*t.request));
    }
    publish_stats();
}

MenuSources GatewayCore::menu_sources() const {
    MenuSources s{requests_.playing(), requests_.timestep(), requests_.timestep_count(), variants_, parameters_.list(),
                  settings_.views.layout, requests_.refresh().on(), menu_page_};
    for (protocol::VariantInfo& v : s.variants)
        v.visible = std::find(settings_.scene.hide.begin(), settings_.scene.hide.end(), v.name) == settings_.scene.hide.end();
    return s;
}

void GatewayCore::menu_tick(protocol::cluster::PoseTick& pose) {
    const auto eyes = views::eyes_of(requests_.head(), config_.tracking.eye_offset_m, settings_.eye_separation_m);
    std::optional<std::string> action;
    if (menu_.open() || requests_.wand().buttons) {  // what it offers is made only while it may show
        const MenuSources sources = menu_sources();
        action = menu_.tick(requests_.wand(), requests_.head().head_to_room, eyes.middle, menu_items(sources), menu_title(sources));
    } else {
        action = menu_.tick(requests_.wand(), requests_.head().head_to_room, eyes.middle, {}, {});
    }
    pose.menu = menu_.shown();
    if (action) perform_menu_action(*action);
}

void GatewayCore::perform_menu_action(const std::string& action) {
    spdlog::info("menu: {}", action);
    if (action == "close") {
        menu_.close();
        return;
    }
    if (action == "page") {
        ++menu_page_;
        return;
    }
    RunningSettings next = settings_;
    next.named.clear();
    if (action == "layout") {
        // The next layout the config allows (`single` is refused where a screen is not one to look at ahead).
        for (config::Layout layout = next_layout(settings_.views.layout); layout != settings_.views.layout; layout = next_layout(layout)) {
            next.views.layout = layout;
            if (change_from_menu({{"views", {{"layout", config::to_string(layout)}}}}, next)) return;
        }
        return;
    }
    constexpr std::string_view variant = "variant:", parameter = "parameter:";
    if (action.starts_with(variant)) {
        const std::string name = action.substr(variant.size());
        auto& hide = next.scene.hide;
        if (const auto it = std::find(hide.begin(), hide.end(), name); it != hide.end()) hide.erase(it);
        else hide.push_back(name);
        change_from_menu({{"scene", {{"hide", hide}}}}, next);
        return;
    }
    if (action.starts_with(parameter)) {
        const std::string rest = action.substr(parameter.size());
        const auto colon = rest.rfind(':');
        const std::string name = rest.substr(0, colon), op = colon == std::string::npos ? "" : rest.substr(colon + 1);
        for (const protocol::ParameterInfo& info : parameters_.list())
            if (info.name == name)
                if (const auto setting = parameter_step(info, op))
                    if (auto p = parameters_.set_by_wand(name, *setting)) {
                        if (link_ && link_->up()) link_->send(*p);
                        requests_.ask_again();  // the next frame shows it
                    }
        return;
    }
    if (const std::string why = act(action); !why.empty()) spdlog::warn("menu: {}", why);
}

bool GatewayCore::change_from_menu(const nlohmann::json& patch, const RunningSettings& next) {
    if (!post_settings_) {
        spdlog::info("menu: {}", apply_settings(next));
        return true;
    }
    const std::vector<std::string> errors = post_settings_(patch);
    for (const std::string& e : errors) spdlog::warn("menu: {} refused: {}", patch.dump(), e);
    return errors.empty();
}

void GatewayCore::publish_stats() {
    const auto now = now_();
    const RequestLoop::Counters requests = requests_.counters();
    const FramePath::Counters frames = frames_.counters();
    std::lock_guard lock(stats_mutex_);
    stats_.uptime_s = std::chrono::duration<double>(now - started_).count();
    stats_.layout = settings_.views.layout;
    stats_.auto_codecs = auto_codecs_.figures();
    stats_.ticks = requests.ticks;
    stats_.link = link_ ? link_->counters() : LinkCounters{};
    stats_.frames = frames.frames;
    stats_.tiles_left_out = frames.tiles_left_out;
    stats_.color_bytes = frames.color_bytes;
    stats_.depth_bytes = frames.depth_bytes;
    stats_.requested = requests.requested;
    stats_.spoiled = requests.spoiled;
    stats_.timed_out = requests.timed_out;
    stats_.held_back = requests.held_back;
    stats_.in_flight = requests.in_flight;
    stats_.in_flight_limit = requests.in_flight_limit;
    stats_.tracking = requests.tracking;
    stats_.parameters = parameters_.list();
    stats_.navigation = {planned_.interaction.navigation, requests_.navigation().grabbing(),
                         math::multiply(requests_.navigation().transform(), settings_.scene.to_room), requests_.wand()};
    stats_.playing = requests_.playing();
    stats_.refresh = requests_.refresh().figures();
    stats_.menu = menu_.shown();
    const views::GuardBandCost band = views::guard_band_cost(planned_);
    stats_.guard_band = {planned_.views.guard_band, band.screen_pixels, band.extra_pixels};
    bytes_in_.sample(now, stats_.link.bytes_in);
    frames_complete_.sample(now, stats_.frames.complete);
    stats_.bandwidth_in_bps_1s = 8 * bytes_in_.per_second(std::chrono::seconds(1));
    stats_.bandwidth_in_bps_10s = 8 * bytes_in_.per_second(std::chrono::seconds(10));
    stats_.frames_per_s = frames_complete_.per_second(std::chrono::seconds(10));
}

void GatewayCore::on_message(Message&& m) {
    if (auto* info = std::get_if<AnimationInfo>(&m)) {
        requests_.animation_info(info->timestep_count, info->current);
    } else if (auto* parameter = std::get_if<ParameterInfo>(&m)) {
        const auto set = parameters_.announced(*parameter, settings_.scene.parameters);
        for (const Parameter& p : set) link_->send(p);
        if (!set.empty()) requests_.replan(planned_);  // the server applies them to frames rendered after: ask for one
        for (const std::string& name : parameters_.newly_unknown(settings_.scene.parameters))
            spdlog::warn("scene.parameters names '{}', which the remote does not offer; kept for a server that does", name);
        publish_stats();
    } else if (auto* variant = std::get_if<VariantInfo>(&m)) {
        const auto known = std::find_if(variants_.begin(), variants_.end(), [&](const VariantInfo& v) { return v.name == variant->name; });
        if (known != variants_.end()) *known = *variant;
        else if (variants_.size() < max_variants) variants_.push_back(*variant);
    } else if (auto* begin = std::get_if<FrameBegin>(&m)) {
        const auto eyes = views::eyes_of(requests_.head(), config_.tracking.eye_offset_m, settings_.eye_separation_m);
        const config::Layout layout = requests_.shape_of(begin->request_id).layout;
        const FramePath::Counters c = frames_.counters();
        frame_on_link_ = {now_(), link_->counters().bytes_in, c.color_bytes.coded + c.depth_bytes.coded, c.color_bytes.raw + c.depth_bytes.raw};
        frames_.begin(std::move(*begin), eyes.middle, layout);
    } else if (auto* tile = std::get_if<Tile>(&m)) {
        frames_.tile(std::move(*tile));
    } else if (auto* end = std::get_if<FrameEnd>(&m)) {
        on_frame_end(*end);
    }
}

void GatewayCore::on_frame_end(const FrameEnd& end) {
    auto_codecs_.frame_ending();  // the link's part of the frame ends here, before any decoding
    const auto link_bytes = link_->counters().bytes_in - frame_on_link_.bytes_in;
    const double link_seconds = std::chrono::duration<double>(now_() - frame_on_link_.begun).count();
    const auto done = frames_.end(end);
    if (!done) return;
    requests_.refresh().frame_measured(link_bytes, link_seconds);
    const bool refresh_frame = requests_.refresh().is_refresh(done->request_id);
    if (refresh_frame) {
        const FramePath::Counters c = frames_.counters();
        requests_.refresh().refresh_frame(done->request_id, done->number, c.color_bytes.coded + c.depth_bytes.coded - frame_on_link_.coded,
                                          c.color_bytes.raw + c.depth_bytes.raw - frame_on_link_.raw);
    }
    requests_.frame_measured((double(end.render_ms) + end.composite_ms) / 1000, double(end.encode_ms) / 1000, link_seconds,
                             link_->counters().rtt_ms ? std::optional<double>(*link_->counters().rtt_ms / 1000) : std::nullopt);
    if (const auto latency = requests_.frame_complete(done->request_id, now_())) {
        std::lock_guard lock(stats_mutex_);
        latencies_.push_back(std::chrono::duration<double, std::milli>(*latency).count());
        if (latencies_.size() > 1000) latencies_.pop_front();
        stats_.latency_histogram.add(latencies_.back());
    }
    publish_stats();  // before the nodes hear of the frame: whoever sees it shown finds it, and every byte of it, counted
    frames_.announce(*done);
    // CONFIG.md views.refresh: the refresh frame is left out of codecs.auto's measurements.
    const auto choice = refresh_frame ? std::nullopt
                                      : auto_codecs_.frame_complete(end, requests_.shape_of(done->request_id), settings_.views.layout,
                                                                    link_->counters().rtt_ms);
    if (choice) {
        spdlog::info("codecs.auto: {}", choice->reason);
        plan();
        requests_.replan(planned_);  // the next request asks with them
        send_codec_settings();
    }
    std::lock_guard lock(stats_mutex_);
    stats_.auto_codecs = auto_codecs_.figures();
}

GatewayStats GatewayCore::stats() const {
    std::lock_guard lock(stats_mutex_);
    GatewayStats s = stats_;  // published by the io thread at each tick and frame
    if (!latencies_.empty()) {
        std::vector<double> sorted(latencies_.begin(), latencies_.end());
        std::sort(sorted.begin(), sorted.end());
        s.latency_ms = {latencies_.back(), std::accumulate(sorted.begin(), sorted.end(), 0.0) / double(sorted.size()),
                        percentile_of_sorted(sorted, 0.5), percentile_of_sorted(sorted, 0.95), sorted.back()};
    }
    if (motion_) s.motion_to_photon = motion_->figures();
    return s;
}

}  // namespace hrr::gateway
