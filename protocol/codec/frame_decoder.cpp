#include "protocol/codec/frame_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/tile_codec.hpp"

namespace hrr::protocol::codec {

Rgba8 to_rgba8(const std::array<float, 4>& c) {
    auto channel = [](float v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
    return {channel(c[0]), channel(c[1]), channel(c[2]), channel(c[3])};
}

std::optional<ProtocolError> decode_tiles(ThreadPool& pool, std::span<const Tile> tiles,
                                          const std::function<ViewTarget*(std::uint16_t)>& target_of) {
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
        if (t.x + t.w > target->color.width || t.y + t.h > target->color.height)
            return report({ErrorCode::value_out_of_range, "tile outside its view"});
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
