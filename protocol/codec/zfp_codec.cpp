#include "protocol/codec/zfp_codec.hpp"

#include <zfp.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "protocol/message_validation.hpp"

namespace hrr::protocol::codec {

namespace {
struct ZfpStream {
    zfp_stream* zfp = zfp_stream_open(nullptr);
    zfp_field* field = zfp_field_alloc();
    bitstream* bits = nullptr;
    ~ZfpStream() {
        if (bits) stream_close(bits);
        zfp_field_free(field);
        zfp_stream_close(zfp);
    }
};

void set_mode(zfp_stream* zfp, double p) {
    if (p == 0.0) zfp_stream_set_reversible(zfp);
    else if (p < 0.0) zfp_stream_set_rate(zfp, -p, zfp_type_float, 2, zfp_false);
    else if (p < 1.0) zfp_stream_set_accuracy(zfp, p);
    else zfp_stream_set_precision(zfp, static_cast<unsigned>(std::min(64.0, std::round(p))));
}
}  // namespace

std::size_t zfp_encode(ImageView<const float> depth, double parameter, ScratchBuffer& out) {
    ZfpStream s;
    zfp_field_set_type(s.field, zfp_type_float);
    zfp_field_set_pointer(s.field, const_cast<float*>(depth.data));
    zfp_field_set_size_2d(s.field, static_cast<std::size_t>(depth.width), static_cast<std::size_t>(depth.height));
    zfp_field_set_stride_2d(s.field, 1, depth.stride);
    set_mode(s.zfp, parameter);
    const std::size_t bound = zfp_stream_maximum_size(s.zfp, s.field);
    s.bits = stream_open(out.reserve(bound).data(), bound);
    zfp_stream_set_bit_stream(s.zfp, s.bits);
    zfp_stream_rewind(s.zfp);
    if (!zfp_write_header(s.zfp, s.field, ZFP_HEADER_FULL) || !zfp_compress(s.zfp, s.field))
        throw std::runtime_error("zfp compression failed");
    return zfp_stream_compressed_size(s.zfp);
}

namespace {
// zfp reads its bit stream a word at a time and trusts the header's sizes:
// we decode from a copy padded to the most the header's mode can consume, so
// that a forged stream cannot make it read past our buffer.
constexpr std::size_t read_ahead_bytes = 64;

void open_bits(ZfpStream& s, std::vector<std::uint8_t>& bytes) {
    if (s.bits) stream_close(s.bits);
    s.bits = stream_open(bytes.data(), bytes.size());
    zfp_stream_set_bit_stream(s.zfp, s.bits);
    zfp_stream_rewind(s.zfp);
}
}  // namespace

bool zfp_decode(std::span<const std::uint8_t> stream, ImageView<float> depth) {
    if (stream.empty() || depth.width > max_view_extent || depth.height > max_view_extent) return false;
    ZfpStream s;
    std::vector<std::uint8_t> padded(stream.begin(), stream.end());
    padded.resize(stream.size() + read_ahead_bytes, 0);
    open_bits(s, padded);
    if (!zfp_read_header(s.zfp, s.field, ZFP_HEADER_FULL)) return false;
    if (s.field->type != zfp_type_float || zfp_field_dimensionality(s.field) != 2 ||
        s.field->nx != static_cast<std::size_t>(depth.width) || s.field->ny != static_cast<std::size_t>(depth.height))
        return false;
    const std::size_t most = zfp_stream_maximum_size(s.zfp, s.field);
    // A mode that could need more than a TILE may carry is no honest encoder's.
    if (most == 0 || most > raw_size_limit(Codec::zfp, std::uint16_t(depth.width), std::uint16_t(depth.height))) return false;
    if (padded.size() < most + read_ahead_bytes) {
        padded.resize(most + read_ahead_bytes, 0);
        open_bits(s, padded);
        if (!zfp_read_header(s.zfp, s.field, ZFP_HEADER_FULL)) return false;
    }
    zfp_field_set_pointer(s.field, depth.data);
    zfp_field_set_stride_2d(s.field, 1, depth.stride);
    // The words decoding consumed must be the stream: fewer leave bytes that are
    // not this tile's, more mean the stream was cut and zeros were decoded.
    const std::size_t consumed = zfp_decompress(s.zfp, s.field);
    const std::size_t word_bytes = stream_word_bits / 8;
    return consumed != 0 && consumed >= stream.size() && consumed - stream.size() < word_bytes;
}

}  // namespace hrr::protocol::codec
