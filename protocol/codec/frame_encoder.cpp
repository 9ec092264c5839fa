#include "protocol/codec/frame_encoder.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "protocol/codec/depth_levels.hpp"

namespace hrr::protocol::codec {

TileGrid tile_grid(int width, int height, int tile_size) {
    return {static_cast<std::uint16_t>((width + tile_size - 1) / tile_size),
            static_cast<std::uint16_t>((height + tile_size - 1) / tile_size)};
}

void FrameEncoder::set_settings(const CodecSettings& settings, EntropyLevel level) {
    if (settings.tile_size != settings_.tile_size) previous_.clear();
    settings_ = settings;
    color_ = color_encoding(settings, level);
    depth_ = depth_encoding(settings, level);
}

void FrameEncoder::retain_only(std::span<const ViewSpec> views) {
    std::erase_if(previous_, [&](const auto& entry) {
        return std::none_of(views.begin(), views.end(), [&](const ViewSpec& v) { return v.view_id == entry.first; });
    });
}

namespace {

template <class T>
bool same_pixels(ImageView<const T> a, ImageView<const T> b) {
    for (int y = 0; y < a.height; ++y)
        if (std::memcmp(a.row(y), b.row(y), sizeof(T) * std::size_t(a.width)) != 0) return false;
    return true;
}

template <class T>
void copy_pixels(ImageView<const T> from, ImageView<T> to) {
    for (int y = 0; y < from.height; ++y) std::memcpy(to.row(y), from.row(y), sizeof(T) * std::size_t(from.width));
}

bool all_background(ImageView<const float> depth, DepthConvention c) {
    const float far = far_depth(c);
    for (int y = 0; y < depth.height; ++y) {
        const float* row = depth.row(y);
        for (int x = 0; x < depth.width; ++x)
            if (row[x] != far) return false;
    }
    return true;
}

}  // namespace

std::vector<Tile> FrameEncoder::encode_view(std::uint64_t frame_id, const ViewSpec& view, ImageView<const Rgba8> color,
                                            ImageView<const float> depth, Rgba8 background, FrameEncodeStats* stats) {
    const auto start = std::chrono::steady_clock::now();
    const int tile = settings_.tile_size;
    const TileGrid g = grid(view);
    const std::size_t cells = std::size_t(g.tiles_x) * g.tiles_y;
    const bool may_background = (settings_.tile_flags_allowed & tile_flag::background) != 0;
    const bool may_unchanged = (settings_.tile_flags_allowed & tile_flag::unchanged) != 0;

    PreviousView* previous = nullptr;
    bool previous_matches = false;
    if (may_unchanged) {
        PreviousView& p = previous_[view.view_id];
        previous_matches = p.width == view.width && p.height == view.height && p.tile_size == tile &&
                           p.convention == view.depth_convention;
        if (!previous_matches) {
            p = PreviousView{view.width, view.height, static_cast<std::uint16_t>(tile), view.depth_convention,
                             Image<Rgba8>(view.width, view.height), Image<float>(view.width, view.height)};
        }
        previous = &p;
    } else {
        previous_.erase(view.view_id);
    }

    std::vector<Tile> tiles(cells * 2);
    pool_.parallel_for(cells * 2, [&](std::size_t task) {
        const std::size_t cell = task / 2;
        const bool is_depth = task % 2 == 1;
        const int x = int(cell % g.tiles_x) * tile, y = int(cell / g.tiles_x) * tile;
        const int w = std::min(tile, int(view.width) - x), h = std::min(tile, int(view.height) - y);
        Tile& t = tiles[task];
        t.frame_id = frame_id;
        t.view_id = view.view_id;
        t.layer = is_depth ? Layer::depth : Layer::color;
        t.x = static_cast<std::uint16_t>(x);
        t.y = static_cast<std::uint16_t>(y);
        t.w = static_cast<std::uint16_t>(w);
        t.h = static_cast<std::uint16_t>(h);
        t.codec = is_depth ? depth_.codec : color_.codec;
        t.jpeg_subsampling = is_depth ? JpegSubsampling::s444 : color_.jpeg_subsampling;
        const auto depth_tile = depth.sub(x, y, w, h);
        if (may_background && all_background(depth_tile, view.depth_convention)) {
            t.tile_flags = tile_flag::background;
        } else if (is_depth) {
            if (previous) {
                const auto kept = previous->depth.view().sub(x, y, w, h);
                if (previous_matches && same_pixels<float>(depth_tile, kept)) t.tile_flags = tile_flag::unchanged;
                else copy_pixels<float>(depth_tile, kept);
            }
        } else if (previous) {
            const auto kept = previous->color.view().sub(x, y, w, h);
            if (previous_matches && same_pixels<Rgba8>(color.sub(x, y, w, h), kept)) t.tile_flags = tile_flag::unchanged;
            else copy_pixels<Rgba8>(color.sub(x, y, w, h), kept);
        }
        if (t.tile_flags != 0) {
            // "Previous" must hold what the decoder holds: a BACKGROUND tile is
            // the background colour and the far depth there, whatever was rendered.
            if (previous && t.tile_flags == tile_flag::background) {
                const auto kept_depth = previous->depth.view().sub(x, y, w, h);
                const auto kept_color = previous->color.view().sub(x, y, w, h);
                for (int row = 0; row < h; ++row) {
                    if (is_depth) std::fill_n(kept_depth.row(row), w, far_depth(view.depth_convention));
                    else std::fill_n(kept_color.row(row), w, background);
                }
            }
            return;
        }
        EncodedTile e = is_depth ? encode_depth(depth_tile, view.depth_convention, depth_) : encode_color(color.sub(x, y, w, h), color_);
        t.entropy = e.entropy;
        t.raw_size = e.raw_size;
        t.data = std::move(e.data);
    });

    if (stats) {
        *stats = FrameEncodeStats{};
        for (const Tile& t : tiles) {
            ++stats->tiles;
            stats->background_tiles += t.tile_flags == tile_flag::background;
            stats->unchanged_tiles += t.tile_flags == tile_flag::unchanged;
            stats->raw_bytes += t.raw_size;
            stats->encoded_bytes += t.data.size();
        }
        stats->encode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    }
    return tiles;
}

}  // namespace hrr::protocol::codec
