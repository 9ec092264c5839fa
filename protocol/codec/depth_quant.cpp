#include "protocol/codec/depth_quant.hpp"

#include <algorithm>
#include <cassert>
#include <cstdlib>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant_kernels.hpp"

namespace hrr::protocol::codec {

std::size_t quant_encoded_size(int width, int height) {
    if (width <= 0 || height <= 0) return 0;
    return std::size_t((width + 3) / 4) * std::size_t((height + 3) / 4) * quant_block_bytes;
}

namespace {

std::uint32_t decode_weight(const QuantFormat& f, std::uint32_t a, std::uint32_t b, std::uint32_t w, std::uint32_t far) {
    if (a <= b) return a + ((b - a) * w + f.rounding) / f.divisor;
    if (w == f.bg_weight) return far;
    return b + ((a - b) * w + f.rounding) / f.bg_divisor;
}

// The decoded levels f(0..15) of a block's end points.
struct LevelTable {
    std::uint32_t f[16];
    LevelTable(const QuantFormat& q, std::uint32_t a, std::uint32_t b, std::uint32_t far) {
        for (std::uint32_t w = 0; w <= q.bg_weight; ++w) f[w] = decode_weight(q, a, b, w, far);
    }
};

// The weight in [0, top] whose decoded level is nearest to v. Decoded levels
// f(w) do not decrease with w, so the nearest is the number of midpoints
// f(k) + f(k+1) (doubled, to stay in integers) that 2v lies strictly above;
// a tie between two levels goes to the lower one. The vector kernels count
// the same midpoints, so both produce the same bytes.
std::uint32_t nearest_weight(const LevelTable& t, std::uint32_t top, std::uint32_t v) {
    std::uint32_t w = 0;
    for (std::uint32_t k = 0; k < top; ++k)
        if (2 * v > t.f[k] + t.f[k + 1]) ++w;
    return w;
}

void put_le(std::uint8_t* out, std::uint64_t v, unsigned bytes) {
    for (unsigned i = 0; i < bytes; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t get_le(const std::uint8_t* in, unsigned bytes) {
    std::uint64_t v = 0;
    for (unsigned i = 0; i < bytes; ++i) v |= std::uint64_t{in[i]} << (8 * i);
    return v;
}

void encode_block(const QuantFormat& f, const std::uint32_t (&v)[16], DepthConvention c, std::uint8_t* out) {
    const std::uint32_t far = far_level(c, f.max_level);
    std::uint32_t lo = UINT32_MAX, hi = 0;
    int background = 0;
    for (std::uint32_t x : v) {
        if (x == far) {
            ++background;
        } else {
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
    }
    std::uint32_t a, b;
    std::uint32_t w[16];
    if (background == 16) {
        a = f.max_level;
        b = f.max_level - 1;
        std::fill(std::begin(w), std::end(w), f.bg_weight);
    } else if (background == 0) {
        a = lo;
        b = hi;
        const LevelTable table(f, a, b, far);
        for (int i = 0; i < 16; ++i) w[i] = nearest_weight(table, f.bg_weight, v[i]);
    } else if (lo == hi) {
        // Background plus one value m: encodings chosen so that m decodes exactly.
        const bool zero = lo == 0;
        a = zero ? 1 : lo;
        b = zero ? 0 : lo - 1;
        for (int i = 0; i < 16; ++i) w[i] = v[i] == far ? f.bg_weight : (zero ? 0 : f.bg_divisor);
    } else {
        a = hi;
        b = lo;
        const LevelTable table(f, a, b, far);
        for (int i = 0; i < 16; ++i) w[i] = v[i] == far ? f.bg_weight : nearest_weight(table, f.bg_weight - 1, v[i]);
    }
    std::uint64_t weights = 0;
    for (int i = 0; i < 16; ++i) weights |= std::uint64_t{w[i]} << (f.weight_bits * unsigned(i));
    put_le(out, a, f.end_bytes);
    put_le(out + f.end_bytes, b, f.end_bytes);
    put_le(out + 2 * f.end_bytes, weights, 12 - 2 * f.end_bytes);
}

}  // namespace

namespace reference {

std::uint32_t nearest_weight(QuantKind kind, std::uint32_t a, std::uint32_t b, std::uint32_t v) {
    const QuantFormat f = format_of(kind);
    // The far level only fills the background weight's entry, which no surface pixel is given.
    const LevelTable table(f, a, b, f.max_level);
    return codec::nearest_weight(table, a <= b ? f.bg_weight : f.bg_weight - 1, v);
}


void quant_encode(QuantKind kind, ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    const QuantFormat f = format_of(kind);
    assert(out.size() == quant_encoded_size(depth.width, depth.height));
    std::uint8_t* block_out = out.data();
    for (int by = 0; by < depth.height; by += 4)
        for (int bx = 0; bx < depth.width; bx += 4) {
            std::uint32_t v[16];
            for (int r = 0; r < 4; ++r)
                for (int col = 0; col < 4; ++col) {
                    // Missing pixels of an edge block repeat the nearest pixel of the tile.
                    const int x = std::min(bx + col, depth.width - 1), y = std::min(by + r, depth.height - 1);
                    v[4 * r + col] = depth_to_level(depth.at(x, y), c, f.max_level);
                }
            encode_block(f, v, c, block_out);
            block_out += quant_block_bytes;
        }
}

bool quant_decode(QuantKind kind, std::span<const std::uint8_t> in, DepthConvention c, ImageView<float> depth) {
    if (in.size() != quant_encoded_size(depth.width, depth.height)) return false;
    const QuantFormat f = format_of(kind);
    const std::uint32_t far = far_level(c, f.max_level);
    const std::uint64_t mask = (1u << f.weight_bits) - 1;
    const std::uint8_t* block = in.data();
    for (int by = 0; by < depth.height; by += 4)
        for (int bx = 0; bx < depth.width; bx += 4) {
            const auto a = static_cast<std::uint32_t>(get_le(block, f.end_bytes));
            const auto b = static_cast<std::uint32_t>(get_le(block + f.end_bytes, f.end_bytes));
            const std::uint64_t weights = get_le(block + 2 * f.end_bytes, 12 - 2 * f.end_bytes);
            const LevelTable table(f, a, b, far);
            float depth_of[16];
            for (std::uint32_t w = 0; w <= f.bg_weight; ++w) depth_of[w] = level_to_depth(table.f[w], f.max_level);
            for (int r = 0; r < 4 && by + r < depth.height; ++r)
                for (int col = 0; col < 4 && bx + col < depth.width; ++col)
                    depth.at(bx + col, by + r) = depth_of[(weights >> (f.weight_bits * unsigned(4 * r + col))) & mask];
            block += quant_block_bytes;
        }
    return true;
}

}  // namespace reference

void quant_encode(QuantKind kind, ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    assert(out.size() == quant_encoded_size(depth.width, depth.height));
    if (kernels::have_avx2()) return kernels::quant_encode_avx2(kind, depth, c, out);
    reference::quant_encode(kind, depth, c, out);
}

bool quant_decode(QuantKind kind, std::span<const std::uint8_t> in, DepthConvention c, ImageView<float> depth) {
    if (!kernels::have_avx2()) return reference::quant_decode(kind, in, c, depth);
    // The kernel trusts its input's size: checked here, as the reference checks it.
    if (in.size() != quant_encoded_size(depth.width, depth.height)) return false;
    kernels::quant_decode_avx2(kind, in, c, depth);
    return true;
}

const char* depth_kernel_name() { return kernels::have_avx2() ? "avx2" : "scalar"; }

}  // namespace hrr::protocol::codec
