#include "gateway/tile_continuity.hpp"

#include <algorithm>

namespace hrr::gateway {

using protocol::Tile;
namespace tile_flag = protocol::tile_flag;

TileContinuity::Position TileContinuity::position_of(const Tile& tile) {
    return std::uint64_t{tile.view_id} << 33 | std::uint64_t(tile.layer == protocol::Layer::depth) << 32 | std::uint64_t{tile.y} << 16 | tile.x;
}

void TileContinuity::frame_begins(std::span<const protocol::FrameView> views) {
    std::map<std::uint16_t, Geometry> now;
    for (const protocol::FrameView& v : views) now[v.spec.view_id] = Geometry{v.spec.width, v.spec.height, v.spec.depth_convention, v.tiles_x, v.tiles_y};
    // A view changed (a resize, another tile size or depth convention: the remote and the nodes start it
    // afresh): what is kept of it is of no more use, and no node holds any of it. A view merely absent
    // from this frame (its screen behind the eye, say) keeps what is kept of it: the remote's UNCHANGED
    // tiles of it refer to its last frame that had it, and a node whose frame before lacks it gets that.
    std::unordered_set<std::uint16_t> changed;
    for (const auto& [view, geometry] : now) {
        if (const auto before = geometry_.find(view); before != geometry_.end() && before->second != geometry) changed.insert(view);
        geometry_[view] = geometry;
    }
    // Bounded: the views of the frame now and at most max_views gone ones (a layout changed at run time
    // leaves views that never come back), a tile a position.
    const bool too_many = geometry_.size() > now.size() + protocol::max_views;
    const auto dropped = [&](std::uint16_t view) { return changed.contains(view) || (too_many && !now.contains(view)); };
    std::erase_if(content_, [&](const auto& kept) { return dropped(kept.second->view_id); });
    for (auto& [rank, held] : held_) std::erase_if(held, [&](Position at) { return dropped(std::uint16_t(at >> 33)); });
    if (too_many) std::erase_if(geometry_, [&](const auto& g) { return !now.contains(g.first); });
    clear_frame_now();
}

void TileContinuity::clear_frame_now() {
    given_.clear();
    flagged_.clear();
    doomed_.clear();
    refused_ = false;
    changed_.clear();
}

void TileContinuity::frame_refused() { refused_ = true; }

void TileContinuity::remember(const std::shared_ptr<const Tile>& tile) {
    if (tile->tile_flags & tile_flag::unchanged) return;
    const Position at = position_of(*tile);
    content_[at] = tile;
    if (refused_) changed_.insert(at);
}

const std::shared_ptr<const Tile>& TileContinuity::for_node(int rank, const std::shared_ptr<const Tile>& tile) {
    const Position at = position_of(*tile);
    if (!(tile->tile_flags & tile_flag::unchanged)) {
        given_[rank].insert(at);
        return tile;
    }
    if (const auto held = held_.find(rank); held != held_.end() && held->second.contains(at)) {
        given_[rank].insert(at);
        flagged_.insert(rank);
        return tile;
    }
    const auto kept = content_.find(at);
    if (kept == content_.end() || kept->second->w != tile->w || kept->second->h != tile->h) return tile;  // nothing better to give
    given_[rank].insert(at);
    return kept->second;
}

void TileContinuity::frame_ends() {
    if (refused_) {
        for (auto& [rank, held] : held_) std::erase_if(held, [&](Position at) { return changed_.contains(at); });
    } else {
        held_ = std::move(given_);
    }
    for (int rank : doomed_) held_.erase(rank);
    clear_frame_now();
}

void TileContinuity::node_lost_frame(int rank) {
    held_.erase(rank);
    if (flagged_.contains(rank)) doomed_.insert(rank);
}

void TileContinuity::forget() {
    content_.clear();
    held_.clear();
    clear_frame_now();
}

}  // namespace hrr::gateway
