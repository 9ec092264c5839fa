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

// The tile's bytes after the entropy stage: its own data when there is none.
std::optional<std::span<const std::uint8_t>> raw_bytes(const Tile& t) {
    if (t.entropy == Entropy::none) return std::span<const std::uint8_t>(t.data);
    const auto buffer = scratch().entropy.reserve(t.raw_size);
    if (!entropy_decode(t.entropy, t.data, buffer)) return std::nullopt;
    return std::span<const std::uint8_t>(buffer);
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
    if (!codec_fits_layer(t.codec, Layer::color))
        return ProtocolError{ErrorCode::codec_unsupported, std::string(to_string(t.codec)) + " is not a colour codec"};
    if (codec_has_fixed_raw_size(t.codec) && t.raw_size != raw_size_limit(t.codec, t.w, t.h))
        return decode_failed(t, "raw_size does not fit the tile");
    const auto raw = raw_bytes(t);
    if (!raw) return decode_failed(t, "entropy stage does not decode to raw_size bytes");
    if (t.codec == Codec::rgba8) {
        rgba8_decode(*raw, out);
        return std::nullopt;
    }
    if (!jpeg_decode(*raw, out)) return decode_failed(t, "not a JPEG of the tile's size");
    return std::nullopt;
}

std::optional<ProtocolError> decode_depth(const Tile& t, DepthConvention c, ImageView<float> out) {
    if (!codec_fits_layer(t.codec, Layer::depth))
        return ProtocolError{ErrorCode::codec_unsupported, std::string(to_string(t.codec)) + " is not a depth codec"};
    if (codec_has_fixed_raw_size(t.codec) && t.raw_size != raw_size_limit(t.codec, t.w, t.h))
        return decode_failed(t, "raw_size does not fit the tile");
    const auto raw = raw_bytes(t);
    if (!raw) return decode_failed(t, "entropy stage does not decode to raw_size bytes");
    switch (t.codec) {
        case Codec::f32: f32_decode(*raw, out); break;
        case Codec::u24: u24_decode(*raw, out); break;
        case Codec::quant24: quant_decode(QuantKind::q24, *raw, c, out); break;
        case Codec::quant16: quant_decode(QuantKind::q16, *raw, c, out); break;
        case Codec::zfp:
            if (!zfp_decode(*raw, out)) return decode_failed(t, "not a zfp stream of the tile's size");
            break;
        default: break;
    }
    return std::nullopt;
}

}  // namespace hrr::protocol::codec
