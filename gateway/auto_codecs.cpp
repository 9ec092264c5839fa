#include "gateway/auto_codecs.hpp"

#include <algorithm>

#include "gateway/codec_settings.hpp"

namespace hrr::gateway {

using namespace protocol;

void AutoCodecs::restart(const config::CodecConfig& c, const config::ViewsConfig& views, int requests_in_flight) {
    open_.valid = false;  // a frame begun before teaches the new policy nothing
    figures_.reset();
    if (!c.automatic) {
        policy_.reset();
        return;
    }
    // Starts from the configured chain where it is one of codecs.auto's, else from Quant+Zstd/Zstd.
    std::size_t start = chain_of(c).value_or(2);
    if (!c.auto_lossy_color && c.color == config::ColorCodec::jpeg) start = 2;
    const bool scale_allowed = views.layout == config::Layout::screens;
    const double scale = scale_allowed ? std::max(views.scale, c.auto_min_scale) : views.scale;
    policy_.emplace(CodecPolicy::Floor{c.auto_min_scale, c.auto_target_hz, c.auto_lossy_color, scale_allowed}, requests_in_flight, start, scale);
}

config::CodecConfig AutoCodecs::codecs(const config::CodecConfig& configured) const {
    return policy_ ? with_chain(configured, auto_chains[policy_->current().chain]) : configured;
}

config::ViewsConfig AutoCodecs::views(const config::ViewsConfig& configured) const {
    config::ViewsConfig v = configured;
    if (policy_ && v.layout == config::Layout::screens) v.scale = policy_->current().scale;
    return v;
}

void AutoCodecs::frame_begun(const FrameBegin& begin) {
    if (!policy_) return;
    // The chain's settings as a tile would carry them (the configured rest is of no matter to the codecs).
    open_ = {now_(), {}, bytes_in_(), 0, {}, codec_settings(with_chain(config::CodecConfig{}, auto_chains[policy_->current().chain])), true, true};
    for (const FrameView& v : begin.views) open_.seen.whole_pixels += std::uint64_t(v.spec.width) * v.spec.height;
}

void AutoCodecs::tile_arrived(const Tile& tile) {
    if (!policy_ || !open_.valid || tile.tile_flags != 0) return;
    // Attributed to the policy's chain only when coded as it says (a frame begun before a switch may not be).
    const CodecSettings& want = open_.expected;
    FrameObservation& seen = open_.seen;
    if (tile.layer == Layer::color) {
        seen.color_coded += tile.data.size();
        open_.one_chain &= tile.codec == want.color_codec && (tile.entropy == Entropy::none || tile.entropy == want.color_entropy);
    } else {
        seen.depth_coded += tile.data.size();
        seen.content_pixels += std::uint64_t(tile.w) * tile.h;
        open_.one_chain &= tile.codec == want.depth_codec && (tile.entropy == Entropy::none || tile.entropy == want.depth_entropy);
    }
}

void AutoCodecs::frame_ending() {
    if (!policy_) return;
    open_.ended = now_();
    open_.bytes_in_at_end = bytes_in_();
}

std::optional<AutoChoice> AutoCodecs::frame_complete(const FrameEnd& end, const RequestShape& shape, config::Layout running_layout,
                                                     std::optional<double> rtt_ms) {
    if (!policy_ || !open_.valid) return std::nullopt;
    open_.valid = false;
    if (shape.layout != running_layout) return std::nullopt;  // planned before a layout change: not what runs now
    const auto now = now_();
    FrameObservation f = open_.seen;
    if (open_.one_chain) f.chain = policy_->current().chain;
    f.scale = shape.scale;
    f.wire_bytes = open_.bytes_in_at_end - open_.bytes_in_at_begin;
    f.span_s = std::chrono::duration<double>(open_.ended - open_.begun).count();
    f.render_ms = end.render_ms;
    f.composite_ms = end.composite_ms;
    f.encode_ms = end.encode_ms;
    policy_->observe(f, now);
    auto choice = policy_->decide(now, rtt_ms);
    figures_ = AutoCodecFigures{auto_chains[policy_->current().chain].name, policy_->current().scale, policy_->current().predicted_hz,
                                policy_->link_bytes_per_s(), policy_->current().reason, policy_->switches()};
    return choice;
}

}  // namespace hrr::gateway
