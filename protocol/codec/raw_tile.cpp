#include "protocol/codec/raw_tile.hpp"

#include "common/image/image.hpp"
#include "protocol/codec/tile_codec.hpp"

namespace hrr::protocol::codec {

std::optional<ProtocolError> make_raw(Tile& tile, DepthConvention convention) {
    if (tile.tile_flags != 0) return std::nullopt;
    LayerEncoding raw;
    raw.entropy = Entropy::none;
    EncodedTile encoded;
    if (tile.layer == Layer::color) {
        if (tile.codec == Codec::rgba8 && tile.entropy == Entropy::none) return std::nullopt;  // raw already
        Image<Rgba8> pixels(tile.w, tile.h);
        if (auto e = decode_color(tile, pixels.view())) return e;
        raw.codec = Codec::rgba8;
        encoded = encode_color(pixels.view(), raw);
    } else {
        if (tile.codec == Codec::f32 && tile.entropy == Entropy::none) return std::nullopt;
        Image<float> pixels(tile.w, tile.h);
        if (auto e = decode_depth(tile, convention, pixels.view())) return e;
        raw.codec = Codec::f32;
        encoded = encode_depth(pixels.view(), convention, raw);
    }
    tile.codec = raw.codec;
    tile.entropy = Entropy::none;
    tile.raw_size = encoded.raw_size;
    tile.data = std::move(encoded.data);
    return std::nullopt;
}

}  // namespace hrr::protocol::codec
