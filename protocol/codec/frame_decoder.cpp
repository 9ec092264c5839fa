#include "protocol/codec/frame_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/tile_codec.hpp"

namespace hrr::protocol::codec {

Rgba8 to_rgba8(const std::array<float, 4>& c) {
    auto channel = [](float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
    return {channel(c[0]), channel(c[1]), channel(c[2]), channel(c[3])};
}

std::optional<std::size_t> first_overlapping_tile(std::span<const Tile> tiles) {
    std::map<std::pair<std::uint16_t, Layer>, std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < tiles.size(); ++i) groups[{tiles[i].view_id, tiles[i].layer}].push_back(i);
    std::optional<std::size_t> first;
    for (const auto& [key, members] : groups) {
        // Cells as coarse as every tile edge allows: a grid of 256² tiles costs a few hundred cells,
        // and no layout more than one bit a pixel of the area the tiles span (at most 16384²).
        unsigned cell = 0, extent_x = 0, extent_y = 0;
        for (std::size_t i : members) {
            const Tile& t = tiles[i];
            for (unsigned edge : {unsigned(t.x), unsigned(t.y), unsigned(t.w), unsigned(t.h)}) cell = std::gcd(cell, edge);
            extent_x = std::max(extent_x, unsigned(t.x) + t.w);
            extent_y = std::max(extent_y, unsigned(t.y) + t.h);
        }
        if (cell == 0) continue;  // only empty tiles: nothing can overlap
        const std::size_t cells_x = extent_x / cell, cells_y = extent_y / cell;
        std::vector<bool> covered(cells_x * cells_y, false);
        for (std::size_t i : members) {
            if (first && i > *first) break;
            const Tile& t = tiles[i];
            bool overlaps = false;
            for (std::size_t cy = t.y / cell; cy < (std::size_t(t.y) + t.h) / cell && !overlaps; ++cy)
                for (std::size_t cx = t.x / cell; cx < (std::size_t(t.x) + t.w) / cell; ++cx) {
                    if (covered[cy * cells_x + cx]) {
                        overlaps = true;
                        break;
                    }
                    covered[cy * cells_x + cx] = true;
                }
            if (overlaps) {
                first = first ? std::min(*first, i) : i;
                break;
            }
        }
    }
    return first;
}

std::optional<ProtocolError> decode_tiles(ThreadPool& pool, std::span<const Tile> tiles,
                                          const std::function<ViewTarget*(std::uint16_t)>& target_of) {
    // Overlapping tiles would be decoded by two threads into the same pixels: refused before any is.
    if (const auto i = first_overlapping_tile(tiles))
        return ProtocolError{ErrorCode::value_out_of_range, "tile " + std::to_string(*i) + " at (" + std::to_string(tiles[*i].x) + ", " +
                                                                std::to_string(tiles[*i].y) + ") of view " +
                                                                std::to_string(tiles[*i].view_id) + " overlaps an earlier tile"};
    // The error of the lowest-numbered bad tile, whatever order the threads ran in.
    std::mutex mutex;
    std::optional<ProtocolError> first;
    std::size_t first_index = SIZE_MAX;
    pool.parallel_for(tiles.size(), [&](std::size_t i) {
        auto report = [&](ProtocolError e) {
            std::lock_guard lock(mutex);
            if (i < first_index) {
                first_index = i;
                first = std::move(e);
            }
        };
        const Tile& t = tiles[i];
        ViewTarget* target = target_of(t.view_id);
        if (!target) return report({ErrorCode::value_out_of_range, "tile for unknown view " + std::to_string(t.view_id)});
        const int width = t.layer == Layer::color ? target->color.width : target->depth.width;
        const int height = t.layer == Layer::color ? target->color.height : target->depth.height;
        if (t.x + t.w > width || t.y + t.h > height) return report({ErrorCode::value_out_of_range, "tile outside its view"});
        if (t.tile_flags & tile_flag::unchanged) return;
        if (t.layer == Layer::color) {
            const auto out = target->color.sub(t.x, t.y, t.w, t.h);
            if (t.tile_flags & tile_flag::background) {
                for (int y = 0; y < out.height; ++y) std::fill_n(out.row(y), out.width, target->background);
            } else if (auto e = decode_color(t, out)) {
                report(*e);
            }
        } else {
            const auto out = target->depth.sub(t.x, t.y, t.w, t.h);
            if (t.tile_flags & tile_flag::background) {
                for (int y = 0; y < out.height; ++y) std::fill_n(out.row(y), out.width, far_depth(target->convention));
            } else if (auto e = decode_depth(t, target->convention, out)) {
                report(*e);
            }
        }
    });
    return first;
}

}  // namespace hrr::protocol::codec
