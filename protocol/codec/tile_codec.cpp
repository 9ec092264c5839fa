#include "protocol/codec/tile_codec.hpp"

#include <stdexcept>
#include <string>

#include "protocol/codec/depth_quant.hpp"
#include "protocol/codec/jpeg_codec.hpp"
#include "protocol/codec/raw_codecs.hpp"
#include "protocol/codec/zfp_codec.hpp"
#include "protocol/message_validation.hpp"

namespace hrr::protocol::codec {

namespace {

struct Scratch {
    ScratchBuffer stage;    // the codec's output
    ScratchBuffer entropy;  // the entropy stage's output, or a decoder's input to the codec
};
Scratch& scratch() {
    thread_local Scratch buffers;
    return buffers;
}

// The one copy of an encoded tile: from scratch into its message, at its final size.
EncodedTile with_entropy(std::span<const std::uint8_t> raw, const LayerEncoding& encoding) {
    EncodedTile out;
    out.raw_size = static_cast<std::uint32_t>(raw.size());
    if (encoding.entropy != Entropy::none) {
        auto& buffer = scratch().entropy;
        const std::size_t n = entropy_encode(encoding.entropy, raw, encoding.level, buffer);
        if (n < raw.size()) {
            out.entropy = encoding.entropy;
            out.data.assign(buffer.data(), buffer.data() + n);
            return out;
        }
    }
    out.data.assign(raw.begin(), raw.end());
    out.entropy = Entropy::none;
    return out;
}

ProtocolError decode_failed(const Tile& t, const char* what) {
    return {ErrorCode::decode_failed, std::string(to_string(t.codec)) + " tile " + std::to_string(t.w) + "x" +
                                          std::to_string(t.h) + " at (" + std::to_string(t.x) + ", " + std::to_string(t.y) +
                                          ") of view " + std::to_string(t.view_id) + ": " + what};
}

// A codec of the other layer (or an unknown id) is a field outside its allowed
// set: 6, as message validation says for the same TILE.
ProtocolError wrong_layer(const Tile& t, const char* layer) {
    return {ErrorCode::value_out_of_range,
            "codec " + std::to_string(static_cast<unsigned>(t.codec)) + " (" + to_string(t.codec) + ") is not a " + layer + " codec"};
}

// The sizes a TILE's header claims, judged before a byte is decoded or a
// buffer sized by the peer is reserved.
const char* header_size_problem(const Tile& t) {
    const std::uint64_t limit = raw_size_limit(t.codec, t.w, t.h);
    if (codec_has_fixed_raw_size(t.codec) ? t.raw_size != limit : t.raw_size > limit) return "raw_size does not fit the tile";
    if (t.entropy == Entropy::none && t.data.size() != t.raw_size) return "data_size differs from raw_size without an entropy stage";
    return nullptr;
}

// The tile's bytes after the entropy stage: its own data when there is none.
std::optional<std::span<const std::uint8_t>> raw_bytes(const Tile& t) {
    if (t.entropy == Entropy::none) return std::span<const std::uint8_t>(t.data);
    const auto buffer = scratch().entropy.reserve(t.raw_size);
    if (!entropy_decode(t.entropy, t.data, buffer)) return std::nullopt;
    return std::span<const std::uint8_t>(buffer);
}

// Runs a codec's decoder on the tile's raw bytes; every failure is 9.
template <class Decode>
std::optional<ProtocolError> decode_raw(const Tile& t, Decode&& decode) {
    if (const char* problem = header_size_problem(t)) return decode_failed(t, problem);
    const auto raw = raw_bytes(t);
    if (!raw) return decode_failed(t, "entropy stage does not decode to raw_size bytes");
    if (!decode(*raw)) return decode_failed(t, "data does not decode to exactly this tile");
    return std::nullopt;
}

}  // namespace

LayerEncoding color_encoding(const CodecSettings& s, EntropyLevel level) {
    LayerEncoding e;
    e.codec = s.color_codec;
    e.entropy = s.color_entropy;
    e.level = level;
    e.jpeg_quality = s.jpeg_quality;
    e.jpeg_subsampling = s.jpeg_subsampling;
    return e;
}

LayerEncoding depth_encoding(const CodecSettings& s, EntropyLevel level) {
    LayerEncoding e;
    e.codec = s.depth_codec;
    e.entropy = s.depth_entropy;
    e.level = level;
    e.zfp_parameter = s.zfp_parameter;
    return e;
}

EncodedTile encode_color(ImageView<const Rgba8> rgba, const LayerEncoding& e) {
    auto& stage = scratch().stage;
    const std::size_t pixels = std::size_t(rgba.width) * std::size_t(rgba.height);
    switch (e.codec) {
        case Codec::rgba8: {
            const auto out = stage.reserve(pixels * 4);
            rgba8_encode(rgba, out);
            return with_entropy(out, e);
        }
        case Codec::jpeg: {
            const std::size_t n = jpeg_encode(rgba, e.jpeg_quality, e.jpeg_subsampling, stage);
            return with_entropy({stage.data(), n}, e);
        }
        default: throw std::invalid_argument(std::string(to_string(e.codec)) + " is not a colour codec");
    }
}

EncodedTile encode_depth(ImageView<const float> depth, DepthConvention c, const LayerEncoding& e) {
    auto& stage = scratch().stage;
    const std::size_t pixels = std::size_t(depth.width) * std::size_t(depth.height);
    switch (e.codec) {
        case Codec::f32: {
            const auto out = stage.reserve(pixels * 4);
            f32_encode(depth, out);
            return with_entropy(out, e);
        }
        case Codec::u24: {
            const auto out = stage.reserve(pixels * 3);
            u24_encode(depth, c, out);
            return with_entropy(out, e);
        }
        case Codec::quant24:
        case Codec::quant16: {
            const auto out = stage.reserve(quant_encoded_size(depth.width, depth.height));
            quant_encode(e.codec == Codec::quant24 ? QuantKind::q24 : QuantKind::q16, depth, c, out);
            return with_entropy(out, e);
        }
        case Codec::zfp: {
            const std::size_t n = zfp_encode(depth, e.zfp_parameter, stage);
            return with_entropy({stage.data(), n}, e);
        }
        default: throw std::invalid_argument(std::string(to_string(e.codec)) + " is not a depth codec");
    }
}

std::optional<ProtocolError> decode_color(const Tile& t, ImageView<Rgba8> out) {
    if (!codec_fits_layer(t.codec, Layer::color)) return wrong_layer(t, "colour");
    return decode_raw(t, [&](std::span<const std::uint8_t> raw) {
        return t.codec == Codec::rgba8 ? rgba8_decode(raw, out) : jpeg_decode(raw, out);
    });
}

std::optional<ProtocolError> decode_depth(const Tile& t, DepthConvention c, ImageView<float> out) {
    if (!codec_fits_layer(t.codec, Layer::depth)) return wrong_layer(t, "depth");
    return decode_raw(t, [&](std::span<const std::uint8_t> raw) {
        switch (t.codec) {
            case Codec::f32: return f32_decode(raw, out);
            case Codec::u24: return u24_decode(raw, out);
            case Codec::quant24: return quant_decode(QuantKind::q24, raw, c, out);
            case Codec::quant16: return quant_decode(QuantKind::q16, raw, c, out);
            case Codec::zfp: return zfp_decode(raw, out);
            default: return false;
        }
    });
}

}  // namespace hrr::protocol::codec
