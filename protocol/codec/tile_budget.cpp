#include "protocol/codec/tile_budget.hpp"

#include <zfp.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "protocol/codec/depth_quant.hpp"
#include "protocol/codec/jpeg_codec.hpp"

namespace hrr::protocol::codec {

namespace {

// zfp's own bound for this mode and size (its header included), as the encoder reserves it.
std::size_t zfp_bound(double parameter, int width, int height) {
    std::unique_ptr<zfp_stream, decltype(&zfp_stream_close)> zfp(zfp_stream_open(nullptr), zfp_stream_close);
    std::unique_ptr<zfp_field, decltype(&zfp_field_free)> field(zfp_field_2d(nullptr, zfp_type_float, std::size_t(width), std::size_t(height)),
                                                                zfp_field_free);
    if (parameter == 0.0) zfp_stream_set_reversible(zfp.get());
    else if (parameter < 0.0) zfp_stream_set_rate(zfp.get(), -parameter, zfp_type_float, 2, zfp_false);
    else if (parameter < 1.0) zfp_stream_set_accuracy(zfp.get(), parameter);
    else zfp_stream_set_precision(zfp.get(), static_cast<unsigned>(std::min(64.0, std::round(parameter))));
    return zfp_stream_maximum_size(zfp.get(), field.get());
}

}  // namespace

std::size_t max_tile_data(const LayerEncoding& e, int width, int height) {
    const std::size_t pixels = std::size_t(width) * std::size_t(height);
    switch (e.codec) {
        case Codec::rgba8:
        case Codec::f32: return pixels * 4;
        case Codec::u24: return pixels * 3;
        case Codec::quant24:
        case Codec::quant16: return quant_encoded_size(width, height);
        case Codec::jpeg: return jpeg_max_size(width, height, e.jpeg_subsampling);
        case Codec::zfp: return zfp_bound(e.zfp_parameter, width, height);
    }
    return pixels * 8;
}

std::optional<std::uint16_t> tile_size_within(const CodecSettings& settings, std::uint32_t max_payload) {
    const LayerEncoding color = color_encoding(settings), depth = depth_encoding(settings);
    for (int size = settings.tile_size - settings.tile_size % 16; size >= 16; size -= 16) {
        const std::size_t most = std::max(max_tile_data(color, size, size), max_tile_data(depth, size, size));
        if (tile_fields_bytes + most <= max_payload) return static_cast<std::uint16_t>(size);
    }
    return std::nullopt;
}

}  // namespace hrr::protocol::codec
