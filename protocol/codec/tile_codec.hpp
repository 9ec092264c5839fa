#pragma once
// The one interface to every tile codec: encode a tile's pixels with a layer's
// codec and entropy stage, or decode a TILE's data into a tile-sized view.
// Pure functions over views and byte spans: the frame encoder's thread pool,
// the gateway, the display nodes, the tests and the benchmarks call the same code.

#include <cstdint>
#include <optional>
#include <vector>

#include "common/image/image.hpp"
#include "protocol/codec/entropy.hpp"
#include "protocol/error.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

// How one layer's tiles are encoded.
struct LayerEncoding {
    Codec codec = Codec::rgba8;
    Entropy entropy = Entropy::none;
    EntropyLevel level;
    int jpeg_quality = 90;
    JpegSubsampling jpeg_subsampling = JpegSubsampling::s444;
    double zfp_parameter = 16.0;
};

LayerEncoding color_encoding(const CodecSettings& settings, EntropyLevel level = {});
LayerEncoding depth_encoding(const CodecSettings& settings, EntropyLevel level = {});

struct EncodedTile {
    TileBytes data;  // as a Tile holds it, so that it moves there
    std::uint32_t raw_size = 0;
    // The entropy stage actually used: none where it would not have saved a byte.
    Entropy entropy = Entropy::none;
};

EncodedTile encode_color(ImageView<const Rgba8> rgba, const LayerEncoding& encoding);
EncodedTile encode_depth(ImageView<const float> depth, DepthConvention convention, const LayerEncoding& encoding);

// Decodes an unflagged tile into `out` (w × h). Errors: 6 for a codec of the
// wrong layer (as message validation says), 9 for sizes in the header that do
// not fit the tile or data that does not decode to exactly this tile.
std::optional<ProtocolError> decode_color(const Tile& tile, ImageView<Rgba8> out);
std::optional<ProtocolError> decode_depth(const Tile& tile, DepthConvention convention, ImageView<float> out);

}  // namespace hrr::protocol::codec
