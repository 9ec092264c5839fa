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
    bool changed = false;
    for (const protocol::FrameView& v : views) {
        const Geometry g{v.spec.width, v.spec.height, v.spec.depth_convention};
        now[v.spec.view_id] = g;
        const auto before = geometry_.find(v.spec.view_id);
        changed = changed || (before != geometry_.end() && before->second != g);
    }
    // Rare (a resize, a convention switched at run time): then no node holds anything, of any view.
    if (changed)
        for (auto& [rank, held] : held_) held.clear();
    // Another layout's views: the content of those gone is of no more use (what is kept stays bounded by the views).
    const bool same_views = now.size() == geometry_.size() &&
                            std::equal(now.begin(), now.end(), geometry_.begin(), [](const auto& a, const auto& b) { return a.first == b.first; });
    if (!same_views) std::erase_if(content_, [&](const auto& kept) { return !now.contains(kept.second->view_id); });
    geometry_ = std::move(now);
    given_.clear();
}

void TileContinuity::remember(const std::shared_ptr<const Tile>& tile) {
    if (!(tile->tile_flags & tile_flag::unchanged)) content_[position_of(*tile)] = tile;
}

const std::shared_ptr<const Tile>& TileContinuity::for_node(int rank, const std::shared_ptr<const Tile>& tile) {
    const Position at = position_of(*tile);
    if (!(tile->tile_flags & tile_flag::unchanged)) {
        given_[rank].insert(at);
        return tile;
    }
    if (const auto held = held_.find(rank); held != held_.end() && held->second.contains(at)) {
        given_[rank].insert(at);
        return tile;
    }
    const auto kept = content_.find(at);
    if (kept == content_.end() || kept->second->w != tile->w || kept->second->h != tile->h) return tile;  // nothing better to give
    given_[rank].insert(at);
    return kept->second;
}

void TileContinuity::frame_ends() {
    held_ = std::move(given_);
    given_.clear();
}

void TileContinuity::node_lost_frame(int rank) { held_.erase(rank); }

void TileContinuity::forget() {
    content_.clear();
    held_.clear();
    given_.clear();
}

}  // namespace hrr::gateway
