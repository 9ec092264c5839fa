#include "gateway/refresh_policy.hpp"

#include "gateway/codec_settings.hpp"

namespace hrr::gateway {

namespace {
constexpr std::size_t recent_frames = 8;
}

const char* to_string(RefreshState state) {
    switch (state) {
        case RefreshState::idle: return "idle";
        case RefreshState::requested: return "requested";
        case RefreshState::shown: return "shown";
    }
    return "idle";
}

RefreshPolicy::RefreshPolicy(std::optional<config::RefreshConfig> refresh, Clock::time_point start)
    : config_(refresh), still_since_(start) {}

bool RefreshPolicy::changed(Clock::time_point now) {
    still_since_ = now;
    period_done_ = false;
    const bool give_way = chain_in_force_;
    chain_in_force_ = false;
    figures_.in_force = false;
    figures_.awaiting = false;
    return give_way;
}

RefreshPolicy::Due RefreshPolicy::due(Clock::time_point now, std::uint64_t raw_bytes) {
    const bool forced = forced_;
    if (!config_ || (!forced && (period_done_ || now - still_since_ < std::chrono::milliseconds(config_->after_ms)))) return Due::no;
    period_done_ = true;
    forced_ = false;
    std::uint64_t bytes = 0;
    double seconds = 0;
    for (const Measured& m : recent_) {
        bytes += m.bytes;
        seconds += m.seconds;
    }
    // No frame measured yet: nothing says the link is too slow.
    if (bytes > 0 && seconds > 0) {
        figures_.estimate_s = double(raw_bytes) * ratio_.value_or(1.0) / (double(bytes) / seconds);
        if (figures_.estimate_s > config_->max_s) {
            ++figures_.skipped;
            return Due::skip;
        }
    }
    return Due::refresh;
}

void RefreshPolicy::sent(std::uint64_t request_id) {
    request_ = request_id;
    chain_in_force_ = true;
    figures_.in_force = true;
    figures_.awaiting = true;
    ++figures_.count;
}

void RefreshPolicy::frame_measured(std::uint64_t link_bytes, double link_seconds) {
    if (link_seconds <= 0) return;
    recent_.push_back({link_bytes, link_seconds});
    if (recent_.size() > recent_frames) recent_.pop_front();
}

void RefreshPolicy::refresh_frame(std::uint64_t request_id, std::uint64_t frame_number, std::uint64_t coded, std::uint64_t raw) {
    if (!is_refresh(request_id) || !figures_.awaiting) return;
    figures_.awaiting = false;
    figures_.frame = frame_number;
    if (raw > 0) ratio_ = double(coded) / double(raw);
}

protocol::CodecSettings RefreshPolicy::codecs(protocol::CodecSettings running) const {
    if (!config_) return running;
    config::CodecConfig chain;
    chain.color = config_->color;
    chain.color_entropy = config_->color_entropy;
    chain.depth = config_->depth;
    chain.depth_entropy = config_->depth_entropy;
    const protocol::CodecSettings lossless = codec_settings(chain);
    running.color_codec = lossless.color_codec;
    running.color_entropy = lossless.color_entropy;
    running.depth_codec = lossless.depth_codec;
    running.depth_entropy = lossless.depth_entropy;
    running.tile_flags_allowed &= std::uint8_t(~protocol::tile_flag::unchanged);  // PROTOCOL.md: UNCHANGED never spans a codec change
    return running;
}

}  // namespace hrr::gateway
