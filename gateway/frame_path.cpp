#include "gateway/frame_path.hpp"

#include <spdlog/spdlog.h>

#include "protocol/codec/raw_tile.hpp"

namespace hrr::gateway {

using namespace protocol;

FramePath::FramePath(const config::ClusterConfig& planned, FrameSink& sink, config::TileHandling tiles)
    : planned_(planned), sink_(sink), next_tiles_(tiles) {
    if (tiles == config::TileHandling::decode) decode_pool_ = std::make_unique<ThreadPool>(0);
}

void FramePath::begin(FrameBegin&& begin, const math::Vec3& eyes_middle, config::Layout layout) {
    // gateway.tiles changes between frames only: a frame is forwarded or decoded whole.
    if (next_tiles_ == config::TileHandling::decode && !decode_pool_) decode_pool_ = std::make_unique<ThreadPool>(0);
    if (next_tiles_ == config::TileHandling::forward) decode_pool_.reset();
    open_begin_ = std::move(begin);
    const std::uint64_t number = assembler_.begin(*open_begin_);
    router_.emplace(planned_, open_begin_->views, eyes_middle, layout);
    if (observer_) observer_->frame_begun(*open_begin_);
    sink_.frame_begins(number, *open_begin_, layout == config::Layout::screens);
}

void FramePath::tile(Tile&& tile) {
    const auto number = assembler_.tile(tile);
    if (!number || !router_) return;
    if (tile.tile_flags == 0) {
        TileByteCounts& b = tile.layer == Layer::color ? counters_.color_bytes : counters_.depth_bytes;
        b.coded += tile.data.size();
        b.raw += std::uint64_t(tile.w) * tile.h * 4;
    }
    if (observer_) observer_->tile_arrived(tile);
    if (decode_pool_) held_.push_back(std::move(tile));
    else pass_on(*number, std::move(tile));
}

std::optional<CompletedFrame> FramePath::end(const FrameEnd& end) {
    if (decode_pool_ && assembler_.open_frame()) decode_held_tiles();
    auto done = assembler_.end(end);
    router_.reset();
    open_begin_.reset();
    return done;
}

std::optional<std::uint64_t> FramePath::link_lost() {
    held_.clear();
    const auto cut = assembler_.link_lost();
    router_.reset();
    open_begin_.reset();
    return cut;
}

FramePath::Counters FramePath::counters() const {
    Counters c = counters_;
    c.frames = assembler_.counters();
    return c;
}

void FramePath::pass_on(std::uint64_t number, Tile&& tile) {
    const auto& nodes = router_->nodes_for(tile.view_id, tile.x, tile.y, tile.w, tile.h);
    const bool left_out = nodes.empty() || tile.tile_flags != 0;
    sink_.tile(number, std::make_shared<const Tile>(std::move(tile)), nodes);
    if (left_out) ++counters_.tiles_left_out;
}

void FramePath::decode_held_tiles() {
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
            ++counters_.tiles_refused;
            spdlog::warn("frame {}: a tile does not decode at the gateway: {}", number, errors[i]->text);
        }
        pass_on(number, std::move(held_[i]));
    }
    held_.clear();
}

}  // namespace hrr::gateway
