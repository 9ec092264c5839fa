#pragma once
// Splits a rendered view into tiles and encodes colour and depth tiles in
// parallel, leaving out what the scene does not need: a tile whose depth is
// all background goes as BACKGROUND (colour too), a tile identical to the
// same tile of this view's previous frame as UNCHANGED, each with no data,
// when the client allowed those flags.
//
// Contract: every view encoded is sent. The encoder remembers what it encoded
// as "the previous frame" of that view; a server that spoils requests does so
// before encoding, never after.

#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "protocol/codec/tile_codec.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

struct TileGrid {
    std::uint16_t tiles_x = 0;
    std::uint16_t tiles_y = 0;
};
TileGrid tile_grid(int width, int height, int tile_size);

struct FrameEncodeStats {
    std::uint32_t tiles = 0;
    std::uint32_t background_tiles = 0;
    std::uint32_t unchanged_tiles = 0;
    std::uint64_t raw_bytes = 0;      // after the codec, before the entropy stage
    std::uint64_t encoded_bytes = 0;  // on the wire
    double encode_ms = 0;
};

class FrameEncoder {
public:
    explicit FrameEncoder(ThreadPool& pool) : pool_(pool) {}

    void set_settings(const CodecSettings& settings, EntropyLevel level = {});
    const CodecSettings& settings() const { return settings_; }
    TileGrid grid(const ViewSpec& view) const { return tile_grid(view.width, view.height, settings_.tile_size); }

    // The TILE messages of one view (colour, then depth, for each tile in row-major order).
    // `color` and `depth` are view.width × view.height; `background` is the
    // colour FRAME_BEGIN announces, which a decoder fills BACKGROUND tiles with.
    std::vector<Tile> encode_view(std::uint64_t frame_id, const ViewSpec& view, ImageView<const Rgba8> color,
                                  ImageView<const float> depth, Rgba8 background, FrameEncodeStats* stats = nullptr);

    void forget(std::uint16_t view_id) { previous_.erase(view_id); }
    // Keeps "the previous frame" only of these views (those of the newest
    // request): a client that cycles through view ids cannot grow the store.
    void retain_only(std::span<const ViewSpec> views);
    std::size_t remembered_views() const { return previous_.size(); }

private:
    struct PreviousView {
        std::uint16_t width = 0, height = 0, tile_size = 0;
        DepthConvention convention = DepthConvention::standard;
        Image<Rgba8> color;
        Image<float> depth;
    };

    ThreadPool& pool_;
    CodecSettings settings_;
    LayerEncoding color_;
    LayerEncoding depth_;
    std::map<std::uint16_t, PreviousView> previous_;
};

}  // namespace hrr::protocol::codec
