#include "gateway/gateway_core.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <numeric>

#include "views/view_planner.hpp"
#include "protocol/codec/raw_tile.hpp"

namespace hrr::gateway {

using namespace protocol;
using protocol::cluster::PoseTick;
namespace tick_flag = protocol::cluster::tick_flag;
using Clock = std::chrono::steady_clock;

GatewayCore::GatewayCore(boost::asio::io_context& io, config::ClusterConfig config, FrameSink& sink)
    : io_(io),
      config_(std::move(config)),
      sink_(sink),
      started_(Clock::now()),
      tracker_(config_.tracking, started_),
      policy_({config_.remote.requests_in_flight, std::chrono::milliseconds(config_.remote.timeout_ms), config_.tracking.min_move_m,
               config_.tracking.min_turn_deg}),
      timestep_(config_.scene.timestep),
      tick_timer_(io),
      tiles_mode_(config_.gateway.tiles) {
    if (tiles_mode_ == config::TileHandling::decode) decode_pool_ = std::make_unique<ThreadPool>(0);
    stats_.layout = config_.views.layout;
    restart_auto_policy();
}

void GatewayCore::restart_auto_policy() {
    open_figures_.valid = false;  // a frame begun before teaches the new policy nothing
    if (!config_.codecs.automatic) {
        auto_policy_.reset();
        return;
    }
    const config::CodecConfig& c = config_.codecs;
    // Starts from the configured chain where it is one of codecs.auto's, else from Quant+Zstd/Zstd.
    std::size_t start = chain_of(c).value_or(2);
    if (!c.auto_lossy_color && c.color == config::ColorCodec::jpeg) start = 2;
    const bool scale_allowed = config_.views.layout == config::Layout::screens;
    if (scale_allowed) config_.views.scale = std::max(config_.views.scale, c.auto_min_scale);
    auto_policy_.emplace(CodecPolicy::Floor{c.auto_min_scale, c.auto_target_hz, c.auto_lossy_color, scale_allowed}, config_.remote.requests_in_flight, start,
                         config_.views.scale);
    config_.codecs = with_chain(c, auto_chains[start]);
}

GatewayCore::~GatewayCore() { guard_.revoke(); }

void GatewayCore::start() {
    link_ = std::make_unique<RemoteLink>(io_, config_.remote,
                                         RemoteLink::Handlers{guard_.wrap([this] { on_link_up(); }),
                                                              guard_.wrap([this](Message&& m) { on_message(std::move(m)); }),
                                                              guard_.wrap([this](const CloseReason&) { on_link_down(); })});
    link_->start();
    arm_tick();
}

void GatewayCore::stop() {
    tick_timer_.cancel();
    if (link_) link_->stop();
}

void GatewayCore::arm_tick() {
    tick_timer_.expires_after(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config_.display.rate_hz)));
    tick_timer_.async_wait(guard_.wrap([this](const boost::system::error_code& ec) {
        if (ec) return;
        tick();
        arm_tick();
    }));
}

void GatewayCore::on_tracking_datagram(std::string_view datagram) {
    std::string why;
    if (!tracker_.on_datagram(datagram, Clock::now(), &why) && !why.empty()) spdlog::debug("tracking datagram not used: {}", why);
}

void GatewayCore::on_link_up() {
    policy_.link_reset();
    link_->send(codec_settings(config_.codecs));
    for (const std::string& name : config_.scene.hide) link_->send(Variant{name, false});
    if (config_.scene.timestep >= 0) link_->send(Animation{config_.scene.timestep});
    tick();  // the current request goes out at once
}

std::string GatewayCore::apply_settings(const config::ClusterConfig& reloaded) {
    std::vector<std::string> changed;
    const bool up = link_ && link_->up();
    const config::CodecConfig& wanted = reloaded.codecs;
    const bool auto_changed = wanted.automatic != config_.codecs.automatic || wanted.auto_min_scale != config_.codecs.auto_min_scale ||
                              wanted.auto_target_hz != config_.codecs.auto_target_hz ||
                              wanted.auto_lossy_color != config_.codecs.auto_lossy_color ||
                              (wanted.automatic && reloaded.views.layout != config_.views.layout);
    // While codecs.auto runs, its chain and scale stand in for the file's: a reload that changes
    // nothing else changes nothing, and one that changes codecs.auto's own keys starts it over.
    const bool keep_auto = wanted.automatic && auto_policy_ && !auto_changed;
    const config::CodecConfig codecs = keep_auto ? with_chain(wanted, auto_chains[auto_policy_->current().chain]) : wanted;
    config::ViewsConfig views = reloaded.views;
    if (keep_auto && views.layout == config::Layout::screens) views.scale = auto_policy_->current().scale;
    if (codec_settings(codecs) != codec_settings(config_.codecs) || auto_changed) {
        changed.push_back("codecs");
        config_.codecs = codecs;
    }
    if (reloaded.scene.hide != config_.scene.hide) {
        changed.push_back("scene.hide");
        if (up) {
            const auto& was = config_.scene.hide;
            for (const std::string& name : was)
                if (std::find(reloaded.scene.hide.begin(), reloaded.scene.hide.end(), name) == reloaded.scene.hide.end()) link_->send(Variant{name, true});
            for (const std::string& name : reloaded.scene.hide)
                if (std::find(was.begin(), was.end(), name) == was.end()) link_->send(Variant{name, false});
        }
        config_.scene.hide = reloaded.scene.hide;
    }
    if (reloaded.scene.timestep != config_.scene.timestep || reloaded.scene.play_fps != config_.scene.play_fps) {
        changed.push_back("scene timestep");
        config_.scene.timestep = reloaded.scene.timestep;
        config_.scene.play_fps = reloaded.scene.play_fps;
        timestep_ = config_.scene.timestep;
        if (up && timestep_ >= 0) link_->send(Animation{timestep_});
    }
    if (reloaded.scene.to_room != config_.scene.to_room) {
        changed.push_back("scene.to_room");
        config_.scene.to_room = reloaded.scene.to_room;
    }
    if (!(views == config_.views)) {
        changed.push_back("views");
        config_.views = views;
    }
    if (auto_changed) restart_auto_policy();
    if (std::find(changed.begin(), changed.end(), "codecs") != changed.end() && up) link_->send(codec_settings(config_.codecs));
    if (reloaded.display.eye_separation_m != config_.display.eye_separation_m) {
        changed.push_back("display.eye_separation_m");
        config_.display.eye_separation_m = reloaded.display.eye_separation_m;
    }
    if (reloaded.gateway.tiles != tiles_mode_) {
        changed.push_back("gateway.tiles");
        tiles_mode_ = reloaded.gateway.tiles;
        config_.gateway.tiles = tiles_mode_;
    }
    if (changed.empty()) return "nothing";
    ++changes_;  // the next request asks with the new settings, though the head stood still
    std::string text;
    for (const std::string& c : changed) text += (text.empty() ? "" : ", ") + c;
    return text;
}

void GatewayCore::on_link_down() {
    held_.clear();
    open_figures_.valid = false;
    const auto cut = assembler_.link_lost();
    router_.reset();
    open_begin_.reset();
    publish_stats();
    if (cut) sink_.frame_cut_off(*cut);
}

void GatewayCore::tick() {
    const auto now = Clock::now();
    head_ = tracker_.head(now);
    PoseTick t{++tick_id_, std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count()), head_.head_to_room,
               config_.display.eye_separation_m,
               std::uint8_t((link_ && link_->up() ? tick_flag::link_up : 0) | (tracker_.stale(now) ? tick_flag::pose_stale : 0))};
    sink_.pose_tick(t);
    step_timestep(now);
    const FrameSink::Intake intake = sink_.intake();
    if (intake.frames_refused != frames_refused_) {
        frames_refused_ = intake.frames_refused;
        policy_.request_again();
    }
    const bool due = link_ && link_->up() && policy_.should_request(head_, changes_, now);
    // A frame the nodes could not take would be rendered and sent for nothing: asked for once they can.
    // Counted a tick at a time, so that a node that never drains shows as a count that grows.
    if (due && !intake.can_take_frame) ++ticks_held_;
    if (due && intake.can_take_frame) {
        ViewRequest request;
        request.request_id = policy_.sent(head_, changes_, now);
        request.client_time_ns = t.sent_ns;
        request.timestep = timestep_;
        for (const views::PlannedView& v : views::plan_views(config_, head_).views) request.views.push_back(v.spec);
        request_shapes_.push_back({request.request_id, config_.views.layout, config_.views.scale});
        if (request_shapes_.size() > 32) request_shapes_.pop_front();  // more than requests_in_flight (≤ 8) can answer
        if (!request.views.empty()) link_->send(std::move(request));
    }
    publish_stats();
}

void GatewayCore::step_timestep(Clock::time_point now) {
    // scene.play_fps > 0: play the remote's timesteps, one request each (a timestep is a change).
    if (config_.scene.play_fps <= 0 || timestep_count_ < 2) return;
    const double elapsed = std::chrono::duration<double>(now - started_).count();
    const auto step = std::int32_t(std::int64_t(elapsed * config_.scene.play_fps) % timestep_count_);
    if (step != timestep_) {
        timestep_ = step;
        ++changes_;
    }
}

void LatencyHistogram::add(double ms) {
    const auto bucket = std::lower_bound(bounds_ms.begin(), bounds_ms.end(), ms) - bounds_ms.begin();
    ++counts[std::size_t(bucket)];
    ++count;
    sum_ms += ms;
}

void GatewayCore::publish_stats() {
    const auto now = Clock::now();
    std::lock_guard lock(stats_mutex_);
    stats_.uptime_s = std::chrono::duration<double>(now - started_).count();
    stats_.layout = config_.views.layout;
    if (!auto_policy_) stats_.auto_codecs.reset();
    stats_.ticks = tick_id_;
    stats_.link = link_ ? link_->counters() : LinkCounters{};
    stats_.frames = assembler_.counters();
    stats_.requested = policy_.requested();
    stats_.spoiled = policy_.spoiled();
    stats_.timed_out = policy_.timed_out();
    stats_.held_back = ticks_held_;
    stats_.tracking = tracker_.counters();
    bytes_in_.sample(now, stats_.link.bytes_in);
    frames_complete_.sample(now, stats_.frames.complete);
    stats_.bandwidth_in_bps_1s = 8 * bytes_in_.per_second(std::chrono::seconds(1));
    stats_.bandwidth_in_bps_10s = 8 * bytes_in_.per_second(std::chrono::seconds(10));
    stats_.frames_per_s = frames_complete_.per_second(std::chrono::seconds(10));
}

void GatewayCore::on_message(Message&& m) {
    if (auto* info = std::get_if<AnimationInfo>(&m)) {
        timestep_count_ = std::max<std::uint32_t>(1, info->timestep_count);
        return;
    }
    if (auto* begin = std::get_if<FrameBegin>(&m)) {
        // gateway.tiles changes between frames only: a frame is forwarded or decoded whole.
        if (tiles_mode_ == config::TileHandling::decode && !decode_pool_) decode_pool_ = std::make_unique<ThreadPool>(0);
        if (tiles_mode_ == config::TileHandling::forward) decode_pool_.reset();
        open_begin_ = std::move(*begin);
        const std::uint64_t number = assembler_.begin(*open_begin_);
        const auto eyes = views::eyes_of(head_, config_.tracking.eye_offset_m, config_.display.eye_separation_m);
        const config::Layout layout = shape_of_request(open_begin_->request_id).layout;
        router_.emplace(config_, open_begin_->views, eyes.middle, layout);
        if (auto_policy_) {
            // config_.codecs holds the policy's chain while it runs.
            open_figures_ = {Clock::now(), link_->counters().bytes_in, {}, codec_settings(config_.codecs), true, true};
            for (const FrameView& v : open_begin_->views) open_figures_.seen.whole_pixels += std::uint64_t(v.spec.width) * v.spec.height;
        }
        sink_.frame_begins(number, *open_begin_, layout == config::Layout::screens);
    } else if (auto* tile = std::get_if<Tile>(&m)) {
        const auto number = assembler_.tile(*tile);
        if (!number || !router_) return;
        if (tile->tile_flags == 0) {
            std::lock_guard lock(stats_mutex_);
            TileBytes& b = tile->layer == Layer::color ? stats_.color_bytes : stats_.depth_bytes;
            b.coded += tile->data.size();
            b.raw += std::uint64_t(tile->w) * tile->h * 4;
        }
        if (auto_policy_ && open_figures_.valid && tile->tile_flags == 0) {
            // Attributed to the policy's chain only when coded as it says (a frame begun before a switch may not be).
            const CodecSettings& want = open_figures_.expected;
            FrameObservation& seen = open_figures_.seen;
            if (tile->layer == Layer::color) {
                seen.color_coded += tile->data.size();
                open_figures_.one_chain &= tile->codec == want.color_codec && (tile->entropy == Entropy::none || tile->entropy == want.color_entropy);
            } else {
                seen.depth_coded += tile->data.size();
                seen.content_pixels += std::uint64_t(tile->w) * tile->h;
                open_figures_.one_chain &= tile->codec == want.depth_codec && (tile->entropy == Entropy::none || tile->entropy == want.depth_entropy);
            }
        }
        if (decode_pool_) held_.push_back(std::move(*tile));
        else pass_on(*number, std::move(*tile));
    } else if (auto* end = std::get_if<FrameEnd>(&m)) {
        const auto ended = Clock::now();  // the link's part of the frame ends here, before any decoding
        const std::uint64_t bytes_in_at_end = auto_policy_ ? link_->counters().bytes_in : 0;
        if (decode_pool_ && assembler_.open_frame()) decode_held_tiles();
        const auto done = assembler_.end(*end);
        router_.reset();
        open_begin_.reset();
        if (!done) return;
        const auto latency = policy_.frame_complete(done->request_id, Clock::now());
        if (latency) {
            std::lock_guard lock(stats_mutex_);
            latencies_.push_back(std::chrono::duration<double, std::milli>(*latency).count());
            if (latencies_.size() > 1000) latencies_.pop_front();
            stats_.latency_histogram.add(latencies_.back());
        }
        publish_stats();  // before the nodes hear of the frame: whoever sees it shown finds it, and every byte of it, counted
        sink_.frame_ends(done->number);
        if (auto_policy_ && open_figures_.valid) learn_from_frame(*end, shape_of_request(done->request_id), ended, bytes_in_at_end);
    }
}

void GatewayCore::learn_from_frame(const FrameEnd& end, const RequestShape& shape, Clock::time_point ended, std::uint64_t bytes_in_at_end) {
    open_figures_.valid = false;
    if (shape.layout != config_.views.layout) return;  // planned before a layout change: not what runs now
    const auto now = Clock::now();
    FrameObservation f = open_figures_.seen;
    if (open_figures_.one_chain) f.chain = auto_policy_->current().chain;
    f.scale = shape.scale;
    f.wire_bytes = bytes_in_at_end - open_figures_.bytes_in_at_begin;
    f.span_s = std::chrono::duration<double>(ended - open_figures_.begun).count();
    f.render_ms = end.render_ms;
    f.composite_ms = end.composite_ms;
    f.encode_ms = end.encode_ms;
    auto_policy_->observe(f, now);
    if (const auto choice = auto_policy_->decide(now, link_->counters().rtt_ms)) apply_auto_choice(*choice);
    AutoCodecFigures figures{auto_chains[auto_policy_->current().chain].name, auto_policy_->current().scale, auto_policy_->current().predicted_hz,
                             auto_policy_->link_bytes_per_s(), auto_policy_->current().reason, auto_policy_->switches()};
    std::lock_guard lock(stats_mutex_);
    stats_.auto_codecs = std::move(figures);
}

void GatewayCore::apply_auto_choice(const AutoChoice& choice) {
    spdlog::info("codecs.auto: {}", choice.reason);
    config_.codecs = with_chain(config_.codecs, auto_chains[choice.chain]);
    if (config_.views.layout == config::Layout::screens) config_.views.scale = choice.scale;
    ++changes_;  // the next request asks with them
    if (link_ && link_->up()) link_->send(codec_settings(config_.codecs));
}

void GatewayCore::pass_on(std::uint64_t number, Tile&& tile) {
    const auto& nodes = router_->nodes_for(tile.view_id, tile.x, tile.y, tile.w, tile.h);
    const bool left_out = nodes.empty() || tile.tile_flags != 0;
    sink_.tile(number, std::make_shared<const Tile>(std::move(tile)), nodes);
    if (left_out) {
        std::lock_guard lock(stats_mutex_);
        ++stats_.tiles_left_out;
    }
}

GatewayCore::RequestShape GatewayCore::shape_of_request(std::uint64_t request_id) const {
    for (const RequestShape& r : request_shapes_)
        if (r.id == request_id) return r;
    return {request_id, config_.views.layout, config_.views.scale};  // a frame the remote made of its own accord: as things run now
}

void GatewayCore::decode_held_tiles() {
    const std::uint64_t number = *assembler_.open_frame();
    std::vector<std::optional<ProtocolError>> errors(held_.size());
    decode_pool_->parallel_for(held_.size(), [&](std::size_t i) {
        DepthConvention convention = DepthConvention::standard;
        for (const FrameView& v : open_begin_->views)
            if (v.spec.view_id == held_[i].view_id) convention = v.spec.depth_convention;
        errors[i] = codec::make_raw(held_[i], convention);
    });
    for (std::size_t i = 0; i < held_.size(); ++i) {
        if (errors[i]) {
            // Passed on as it came: the nodes judge it as they would in forward mode.
            ++tiles_refused_;
            spdlog::warn("frame {}: a tile does not decode at the gateway: {}", number, errors[i]->text);
        }
        pass_on(number, std::move(held_[i]));
    }
    held_.clear();
}

GatewayStats GatewayCore::stats() const {
    std::lock_guard lock(stats_mutex_);
    GatewayStats s = stats_;  // published by the io thread at each tick and frame
    if (!latencies_.empty()) {
        std::vector<double> sorted(latencies_.begin(), latencies_.end());
        std::sort(sorted.begin(), sorted.end());
        s.latency_ms = {latencies_.back(), std::accumulate(sorted.begin(), sorted.end(), 0.0) / double(sorted.size()),
                        sorted[sorted.size() / 2], sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)], sorted.back()};
    }
    return s;
}

}  // namespace hrr::gateway
