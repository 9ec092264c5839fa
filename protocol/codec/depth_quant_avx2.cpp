// QUANT24 and QUANT16 with AVX2, one 4×4 block at a time: pixels 0–7 (rows
// 0–1) in one register, 8–15 (rows 2–3) in another. Every decision mirrors the
// scalar reference (depth_quant.cpp), so the bytes and floats are the same.
// The encoder works in two passes over batches of blocks (end points first,
// then weights), so that the CPU overlaps independent blocks instead of
// waiting on each block's long chain from depths to end points to weights.
#include <algorithm>
#include <cstring>

#include "protocol/codec/depth_levels_avx2.hpp"
#include "protocol/codec/depth_quant_kernels.hpp"

namespace hrr::protocol::codec::kernels {

bool have_avx2() {
#if defined(__x86_64__) || defined(__i386__)
    static const bool available = __builtin_cpu_supports("avx2");
    return available;
#else
    return false;
#endif
}

#if defined(__x86_64__) || defined(__i386__)

namespace {

// ⌊x / D⌋ of x < 2^x_bits as (x · ⌈2³⁰/D⌉) >> 30, in integers: with e = D·⌈2³⁰/D⌉ − 2³⁰,
// the error x·e / (D·2³⁰) stays below 1/D, so the floor is exact, when x·e < 2³⁰.
template <std::uint32_t D, unsigned x_bits>
HRR_AVX2 inline __m256i divide(__m256i x) {
    constexpr std::uint64_t magic = ((std::uint64_t{1} << 30) + D - 1) / D;
    static_assert((D * magic - (std::uint64_t{1} << 30)) << x_bits < (std::uint64_t{1} << 30));
    const __m256i m = _mm256_set1_epi32(int(magic));
    const __m256i even = _mm256_srli_epi64(_mm256_mul_epu32(x, m), 30);
    const __m256i odd = _mm256_srli_epi64(_mm256_mul_epu32(_mm256_srli_epi64(x, 32), m), 30);
    return _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
}

// The decoded levels f(w) of eight weights w, by §4's formulas; the background weight gives `far`.
template <QuantKind K>
HRR_AVX2 inline __m256i levels_of(__m256i w, std::uint32_t a, std::uint32_t b, std::uint32_t far) {
    constexpr QuantFormat f = format_of(K);
    const bool plain = a <= b;
    const __m256i span = _mm256_set1_epi32(int(plain ? b - a : a - b));
    // span · w + rounding < 2^(level_bits + weight_bits).
    constexpr unsigned x_bits = f.level_bits + f.weight_bits;
    const __m256i x = _mm256_add_epi32(_mm256_mullo_epi32(span, w), _mm256_set1_epi32(int(f.rounding)));
    const __m256i base = _mm256_set1_epi32(int(plain ? a : b));
    if (plain) return _mm256_add_epi32(base, divide<f.divisor, x_bits>(x));
    const __m256i levels = _mm256_add_epi32(base, divide<f.bg_divisor, x_bits>(x));
    const __m256i is_bg = _mm256_cmpeq_epi32(w, _mm256_set1_epi32(int(f.bg_weight)));
    return _mm256_blendv_epi8(levels, _mm256_set1_epi32(int(far)), is_bg);
}

// A block's end points and packed weights, as they lie in its 12 bytes.
struct Block {
    std::uint32_t a, b;
    std::uint64_t weights;
};

// §4's byte layout: a and b of end_bytes each, then the weights, all little-endian (as x86 is).
template <QuantKind K>
inline Block read_block(const std::uint8_t* in) {
    constexpr unsigned end_bits = 8 * format_of(K).end_bytes;
    constexpr std::uint64_t end_mask = (std::uint64_t{1} << end_bits) - 1;
    std::uint64_t lo8;
    std::uint32_t hi4;
    std::memcpy(&lo8, in, 8);
    std::memcpy(&hi4, in + 8, 4);
    return {static_cast<std::uint32_t>(lo8 & end_mask), static_cast<std::uint32_t>((lo8 >> end_bits) & end_mask),
            (lo8 >> (2 * end_bits)) | (std::uint64_t{hi4} << (64 - 2 * end_bits))};
}

template <QuantKind K>
inline void write_block(const Block& block, std::uint8_t* out) {
    constexpr unsigned end_bits = 8 * format_of(K).end_bytes;
    const std::uint64_t lo8 = std::uint64_t{block.a} | (std::uint64_t{block.b} << end_bits) | (block.weights << (2 * end_bits));
    const auto hi4 = static_cast<std::uint32_t>(block.weights >> (64 - 2 * end_bits));
    std::memcpy(out, &lo8, 8);
    std::memcpy(out + 8, &hi4, 4);
}

// The weights of pixels 0–7 (first) and 8–15 (second), one per 32-bit lane.
template <QuantKind K>
HRR_AVX2 inline void unpack_weights(std::uint64_t weights, __m256i& w01, __m256i& w23) {
    constexpr QuantFormat f = format_of(K);
    const unsigned half = 8 * f.weight_bits;
    const __m256i shifts = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(int(f.weight_bits)));
    const __m256i mask = _mm256_set1_epi32(int(f.bg_weight));
    w01 = _mm256_and_si256(_mm256_srlv_epi32(_mm256_set1_epi32(int(weights & ((std::uint64_t{1} << half) - 1))), shifts), mask);
    w23 = _mm256_and_si256(_mm256_srlv_epi32(_mm256_set1_epi32(int(weights >> half)), shifts), mask);
}

template <QuantKind K>
HRR_AVX2 inline void decode_block(const std::uint8_t* in, std::uint32_t far, float* out, std::ptrdiff_t stride) {
    constexpr QuantFormat f = format_of(K);
    const Block block = read_block<K>(in);
    __m256i w01, w23;
    unpack_weights<K>(block.weights, w01, w23);
    const __m256i first_weights = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256 low = to_depth<f.level_bits>(levels_of<K>(first_weights, block.a, block.b, far));
    __m256 rows01 = _mm256_permutevar8x32_ps(low, w01);
    __m256 rows23 = _mm256_permutevar8x32_ps(low, w23);
    if constexpr (K == QuantKind::q16) {
        // Sixteen weights: a second table for 8–15, picked where bit 3 of the weight is set.
        const __m256 high = to_depth<f.level_bits>(levels_of<K>(_mm256_add_epi32(first_weights, _mm256_set1_epi32(8)), block.a, block.b, far));
        const __m256i seven = _mm256_set1_epi32(7);
        rows01 = _mm256_blendv_ps(rows01, _mm256_permutevar8x32_ps(high, w01), _mm256_castsi256_ps(_mm256_cmpgt_epi32(w01, seven)));
        rows23 = _mm256_blendv_ps(rows23, _mm256_permutevar8x32_ps(high, w23), _mm256_castsi256_ps(_mm256_cmpgt_epi32(w23, seven)));
    }
    _mm_storeu_ps(out, _mm256_castps256_ps128(rows01));
    _mm_storeu_ps(out + stride, _mm256_extractf128_ps(rows01, 1));
    _mm_storeu_ps(out + 2 * stride, _mm256_castps256_ps128(rows23));
    _mm_storeu_ps(out + 3 * stride, _mm256_extractf128_ps(rows23, 1));
}

HRR_AVX2 inline std::uint32_t horizontal_min(__m256i v) {
    v = _mm256_min_epu32(v, _mm256_permute2x128_si256(v, v, 1));
    v = _mm256_min_epu32(v, _mm256_shuffle_epi32(v, 0x4E));
    v = _mm256_min_epu32(v, _mm256_shuffle_epi32(v, 0xB1));
    return static_cast<std::uint32_t>(_mm256_cvtsi256_si32(v));
}
HRR_AVX2 inline std::uint32_t horizontal_max(__m256i v) {
    v = _mm256_max_epu32(v, _mm256_permute2x128_si256(v, v, 1));
    v = _mm256_max_epu32(v, _mm256_shuffle_epi32(v, 0x4E));
    v = _mm256_max_epu32(v, _mm256_shuffle_epi32(v, 0xB1));
    return static_cast<std::uint32_t>(_mm256_cvtsi256_si32(v));
}
HRR_AVX2 inline std::uint32_t horizontal_or(__m256i v) {
    v = _mm256_or_si256(v, _mm256_permute2x128_si256(v, v, 1));
    v = _mm256_or_si256(v, _mm256_shuffle_epi32(v, 0x4E));
    v = _mm256_or_si256(v, _mm256_shuffle_epi32(v, 0xB1));
    return static_cast<std::uint32_t>(_mm256_cvtsi256_si32(v));
}

// Sixteen 16-bit lanes in pixel order from two registers of eight 32-bit lanes.
HRR_AVX2 inline __m256i narrow_to_16(__m256i lo, __m256i hi) {
    return _mm256_permute4x64_epi64(_mm256_packus_epi32(lo, hi), 0xD8);
}
HRR_AVX2 inline __m256i narrow_masks_to_16(__m256i lo, __m256i hi) {
    return _mm256_permute4x64_epi64(_mm256_packs_epi32(lo, hi), 0xD8);
}

// Sixteen 4-bit weights (16-bit lanes, pixel order) as §4's 64-bit integer.
HRR_AVX2 inline std::uint64_t pack_nibbles(__m256i w) {
    // w₂ⱼ + 16·w₂ⱼ₊₁ in 32-bit lane j, then narrowed twice to bytes.
    const __m256i pairs = _mm256_madd_epi16(w, _mm256_set1_epi32(0x00100001));
    const __m256i bytes = _mm256_packus_epi16(_mm256_packus_epi32(pairs, pairs), _mm256_setzero_si256());
    return std::uint64_t(std::uint32_t(_mm256_extract_epi32(bytes, 0))) | (std::uint64_t(std::uint32_t(_mm256_extract_epi32(bytes, 4))) << 32);
}

// Sixteen 3-bit weights (pixels 0–7 and 8–15, one per 32-bit lane) as §4's 48-bit integer.
HRR_AVX2 inline std::uint64_t pack_triples(__m256i w01, __m256i w23) {
    const __m256i shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
    return std::uint64_t{horizontal_or(_mm256_sllv_epi32(w01, shifts))} |
           (std::uint64_t{horizontal_or(_mm256_sllv_epi32(w23, shifts))} << 24);
}

// The smallest 16-bit lane, by the one instruction x86 has for it.
HRR_AVX2 inline std::uint32_t horizontal_min_16(__m256i v) {
    const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_minpos_epu16(m))) & 0xFFFF;
}

// One block's levels and which of its pixels are background (−1), as each format's weights want them:
// QUANT24 in two registers of 32-bit lanes (pixels 0–7, 8–15), QUANT16 in one of 16-bit lanes.
template <QuantKind K>
struct BlockLevels;
template <>
struct BlockLevels<QuantKind::q24> {
    __m256i v01, v23, bg01, bg23;
};
template <>
struct BlockLevels<QuantKind::q16> {
    __m256i v, bg;
};

struct SurfaceRange {
    std::uint32_t lo, hi;  // the smallest and largest surface level
};

// Levels of the block's depths; returns how many pixels are background.
HRR_AVX2 inline int levels_of_block(__m256 d01, __m256 d23, DepthConvention c, BlockLevels<QuantKind::q24>& p) {
    p.v01 = to_levels<24>(d01, c, p.bg01);
    p.v23 = to_levels<24>(d23, c, p.bg23);
    return __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(p.bg01)))) +
           __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(p.bg23))));
}
HRR_AVX2 inline int levels_of_block(__m256 d01, __m256 d23, DepthConvention c, BlockLevels<QuantKind::q16>& p) {
    __m256i bg01, bg23;
    const __m256i v01 = to_levels<16>(d01, c, bg01), v23 = to_levels<16>(d23, c, bg23);
    p.v = narrow_to_16(v01, v23);
    p.bg = narrow_masks_to_16(bg01, bg23);
    return __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(bg01)))) +
           __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(bg23))));
}

// Background out of the way: all ones for the minimum, zero for the maximum.
HRR_AVX2 inline SurfaceRange surface_range(const BlockLevels<QuantKind::q24>& p) {
    const __m256i ones = _mm256_set1_epi32(-1), zero = _mm256_setzero_si256();
    return {horizontal_min(_mm256_min_epu32(_mm256_blendv_epi8(p.v01, ones, p.bg01), _mm256_blendv_epi8(p.v23, ones, p.bg23))),
            horizontal_max(_mm256_max_epu32(_mm256_blendv_epi8(p.v01, zero, p.bg01), _mm256_blendv_epi8(p.v23, zero, p.bg23)))};
}
HRR_AVX2 inline SurfaceRange surface_range(const BlockLevels<QuantKind::q16>& p) {
    // The maximum as the complement of the complements' minimum, x86 having a minimum of 16-bit lanes only.
    const __m256i ones = _mm256_set1_epi32(-1);
    return {horizontal_min_16(_mm256_or_si256(p.v, p.bg)), 0xFFFF - horizontal_min_16(_mm256_xor_si256(_mm256_andnot_si256(p.bg, p.v), ones))};
}

// Sixteen 3-bit weights (16-bit lanes, pixel order) as §4's 48-bit integer.
HRR_AVX2 inline std::uint64_t pack_triples_16(__m256i w) {
    // w₂ⱼ + 8·w₂ⱼ₊₁ in 32-bit lane j, shifted to its place among the four of its half, then the halves' ORs.
    const __m256i pairs = _mm256_madd_epi16(w, _mm256_set1_epi32(0x00080001));
    __m256i x = _mm256_sllv_epi32(pairs, _mm256_setr_epi32(0, 6, 12, 18, 0, 6, 12, 18));
    x = _mm256_or_si256(x, _mm256_shuffle_epi32(x, 0x4E));
    x = _mm256_or_si256(x, _mm256_shuffle_epi32(x, 0xB1));
    return std::uint64_t(std::uint32_t(_mm256_cvtsi256_si32(x))) | (std::uint64_t(std::uint32_t(_mm256_extract_epi32(x, 4))) << 24);
}

// QUANT24 for spans under 2¹⁵ levels (most blocks of smooth depth): with t = v − lo,
// 2v > m ⟺ t > ⌊m/2⌋ − lo for integers, and both sides fit signed 16 bits, so one
// register compares all sixteen pixels. Background pixels' t saturate; they are
// given the background weight afterwards.
HRR_AVX2 inline std::uint64_t nearest_weights_narrow(const BlockLevels<QuantKind::q24>& p, __m256i midpoints, std::uint32_t lo, bool background) {
    const __m256i lo32 = _mm256_set1_epi32(int(lo));
    const __m256i half = _mm256_packs_epi32(_mm256_sub_epi32(_mm256_srli_epi32(midpoints, 1), lo32), _mm256_setzero_si256());
    // Each threshold twice in a 32-bit word, in order, so that a broadcast from memory fills 16 lanes.
    alignas(32) std::uint32_t paired[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(paired), _mm256_unpacklo_epi16(half, half));
    const __m256i t = narrow_masks_to_16(_mm256_sub_epi32(p.v01, lo32), _mm256_sub_epi32(p.v23, lo32));  // saturating
    __m256i w = _mm256_setzero_si256();
    for (int k = 0; k < 7; ++k) w = _mm256_sub_epi16(w, _mm256_cmpgt_epi16(t, _mm256_set1_epi32(int(paired[k]))));
    if (background) w = _mm256_blendv_epi8(w, _mm256_set1_epi16(7), narrow_masks_to_16(p.bg01, p.bg23));
    return pack_triples_16(w);
}

// QUANT24: the nearest weight of each pixel is the count of doubled midpoints
// f(k) + f(k+1), k < top, below 2v (as nearest_weight in depth_quant.cpp).
HRR_AVX2 inline std::uint64_t nearest_weights(const BlockLevels<QuantKind::q24>& p, std::uint32_t a, std::uint32_t b, std::uint32_t far) {
    const __m256i table = levels_of<QuantKind::q24>(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), a, b, far);
    __m256i midpoints = _mm256_add_epi32(table, _mm256_permutevar8x32_epi32(table, _mm256_setr_epi32(1, 2, 3, 4, 5, 6, 7, 7)));
    // With background only six midpoints count (top = 6): the seventh made unreachable, every block takes seven steps.
    if (a > b) midpoints = _mm256_blend_epi32(midpoints, _mm256_set1_epi32(INT32_MAX), 0x40);
    if ((a <= b ? b - a : a - b) < (1u << 15)) return nearest_weights_narrow(p, midpoints, std::min(a, b), a > b);
    // Through memory: a broadcast from memory costs a load, not a shuffle.
    alignas(32) std::uint32_t midpoint[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(midpoint), midpoints);
    const __m256i twice01 = _mm256_add_epi32(p.v01, p.v01), twice23 = _mm256_add_epi32(p.v23, p.v23);
    __m256i w01 = _mm256_setzero_si256(), w23 = _mm256_setzero_si256();
    for (int k = 0; k < 7; ++k) {
        const __m256i m = _mm256_set1_epi32(int(midpoint[k]));
        w01 = _mm256_sub_epi32(w01, _mm256_cmpgt_epi32(twice01, m));
        w23 = _mm256_sub_epi32(w23, _mm256_cmpgt_epi32(twice23, m));
    }
    if (a > b) {
        const __m256i seven = _mm256_set1_epi32(7);
        w01 = _mm256_blendv_epi8(w01, seven, p.bg01);
        w23 = _mm256_blendv_epi8(w23, seven, p.bg23);
    }
    return pack_triples(w01, w23);
}

// QUANT16's decoded levels f(0..15) in one register of 16-bit lanes. With
// span = q·D + r, f(w) = base + q·w + ⌊(r·w + 7) / D⌋, and r·w + 7 ≤ 14·15 + 7 is
// small enough that a 16-bit multiply-high by ⌈2¹⁶/D⌉ divides it exactly
// (x·e < 2¹⁶ for e = D·⌈2¹⁶/D⌉ − 2¹⁶, which is 14 and 12 for D = 15 and 14).
HRR_AVX2 inline __m256i quant16_levels(std::uint32_t a, std::uint32_t b, std::uint32_t far) {
    constexpr QuantFormat f = format_of(QuantKind::q16);
    const __m256i w = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const bool plain = a <= b;
    const std::uint32_t span = plain ? b - a : a - b, base = plain ? a : b;
    const std::uint32_t q = plain ? span / f.divisor : span / f.bg_divisor, r = span - q * (plain ? f.divisor : f.bg_divisor);
    const auto magic = static_cast<short>(plain ? (65536 + f.divisor - 1) / f.divisor : (65536 + f.bg_divisor - 1) / f.bg_divisor);
    const __m256i fine = _mm256_mulhi_epu16(_mm256_add_epi16(_mm256_mullo_epi16(_mm256_set1_epi16(short(r)), w), _mm256_set1_epi16(short(f.rounding))),
                                            _mm256_set1_epi16(magic));
    const __m256i levels = _mm256_add_epi16(_mm256_add_epi16(_mm256_set1_epi16(short(base)), _mm256_mullo_epi16(_mm256_set1_epi16(short(q)), w)), fine);
    if (plain) return levels;
    const __m256i last = _mm256_setr_epi16(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -1);
    return _mm256_blendv_epi8(levels, _mm256_set1_epi16(short(far)), last);  // the background weight
}

// In a block whose surface levels span at most 15, a pixel's weight depends only
// on the span, on whether the block has background, and on t = v − (the smallest
// level), by translation: f(w) − min is a function of the span alone. Smooth real
// depth at QUANT16's resolution has such spans in most blocks, so the reference's
// weights for every (background, span, t) are tabled once, and such a block's
// weights are one 16-entry byte shuffle of t.
struct SmallSpanWeights {
    static constexpr std::uint32_t largest_span = 15;
    alignas(16) std::uint8_t weight[2][largest_span + 1][16];  // [with background][span][t]
};

const SmallSpanWeights& quant16_small_span_weights() {
    static const SmallSpanWeights table = [] {
        SmallSpanWeights t{};
        for (std::uint32_t span = 0; span <= SmallSpanWeights::largest_span; ++span)
            for (std::uint32_t level = 0; level <= span; ++level) {
                t.weight[0][span][level] = std::uint8_t(reference::nearest_weight(QuantKind::q16, 0, span, level));
                // With background a > b; a span of 0 with background is §4's one-value case, never tabled.
                if (span > 0) t.weight[1][span][level] = std::uint8_t(reference::nearest_weight(QuantKind::q16, span, 0, level));
            }
        return t;
    }();
    return table;
}

HRR_AVX2 inline std::uint64_t small_span_weights(const BlockLevels<QuantKind::q16>& p, std::uint32_t a, std::uint32_t b) {
    const bool background = a > b;
    const std::uint8_t* row = quant16_small_span_weights().weight[background][background ? a - b : b - a];
    const __m256i table = _mm256_broadcastsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(row)));
    // t lies in the low byte of each 16-bit lane (its high byte is 0 for surface pixels): the shuffle looks it up.
    const __m256i t = _mm256_sub_epi16(p.v, _mm256_set1_epi16(short(std::min(a, b))));
    __m256i w = _mm256_and_si256(_mm256_shuffle_epi8(table, t), _mm256_set1_epi16(0xFF));
    if (background) w = _mm256_blendv_epi8(w, _mm256_set1_epi16(15), p.bg);
    return pack_nibbles(w);
}

// QUANT16: the same count over 15 midpoints, in 16-bit lanes so that one register
// holds the whole block. For integers, 2v > f(k) + f(k+1) ⟺ v > ⌊(f(k) + f(k+1)) / 2⌋,
// which fits 16 bits; sign bits are flipped to compare unsigned values as signed.
HRR_AVX2 inline std::uint64_t nearest_weights(const BlockLevels<QuantKind::q16>& p, std::uint32_t a, std::uint32_t b, std::uint32_t far) {
    if ((a <= b ? b - a : a - b) <= SmallSpanWeights::largest_span) return small_span_weights(p, a, b);
    const __m256i f = quant16_levels(a, b, far);
    const __m256i next = _mm256_alignr_epi8(_mm256_permute2x128_si256(f, f, 0x81), f, 2);  // f(k + 1)
    const __m256i sign = _mm256_set1_epi16(short(0x8000));
    // ⌊(x + y) / 2⌋ without overflow: (x & y) + ((x ^ y) >> 1).
    __m256i half = _mm256_add_epi16(_mm256_and_si256(f, next), _mm256_srli_epi16(_mm256_xor_si256(f, next), 1));
    half = _mm256_xor_si256(half, sign);
    // With background only fourteen midpoints count: the fifteenth made unreachable (the largest signed value).
    if (a > b) half = _mm256_blendv_epi8(half, _mm256_set1_epi16(0x7FFF), _mm256_setr_epi16(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -1, 0));
    // Each midpoint twice in a 32-bit word, so that a broadcast from memory (a load, not a shuffle) fills 16 lanes:
    // words 0–3 hold midpoints 0–3, 4–7 hold 8–11, 8–11 hold 4–7, 12–15 hold 12–15.
    alignas(32) std::uint32_t paired[16];
    _mm256_store_si256(reinterpret_cast<__m256i*>(paired), _mm256_unpacklo_epi16(half, half));
    _mm256_store_si256(reinterpret_cast<__m256i*>(paired + 8), _mm256_unpackhi_epi16(half, half));
    constexpr int word_of[15] = {0, 1, 2, 3, 8, 9, 10, 11, 4, 5, 6, 7, 12, 13, 14};
    const __m256i v = _mm256_xor_si256(p.v, sign);
    __m256i w = _mm256_setzero_si256();
    for (int k = 0; k < 15; ++k) w = _mm256_sub_epi16(w, _mm256_cmpgt_epi16(v, _mm256_set1_epi32(int(paired[word_of[k]]))));
    if (a > b) w = _mm256_blendv_epi8(w, _mm256_set1_epi16(15), p.bg);
    return pack_nibbles(w);
}

// One weight for every surface pixel and the background weight for the rest, packed.
HRR_AVX2 inline std::uint64_t uniform_weights(const BlockLevels<QuantKind::q24>& p, std::uint32_t surface) {
    const __m256i s = _mm256_set1_epi32(int(surface)), bg = _mm256_set1_epi32(7);
    return pack_triples(_mm256_blendv_epi8(s, bg, p.bg01), _mm256_blendv_epi8(s, bg, p.bg23));
}
HRR_AVX2 inline std::uint64_t uniform_weights(const BlockLevels<QuantKind::q16>& p, std::uint32_t surface) {
    return pack_nibbles(_mm256_blendv_epi8(_mm256_set1_epi16(short(surface)), _mm256_set1_epi16(15), p.bg));
}

// A block whose end points are known and whose weights are still to be chosen.
template <QuantKind K>
struct PendingBlock {
    BlockLevels<K> levels;
    Block block;
    std::uint8_t* out;
};

// The first half of a block's encoding: levels, end points, and every block
// whose weights follow from its background alone (§4's special cases) written
// at once. True when the nearest weights are still to be chosen.
template <QuantKind K>
HRR_AVX2 inline bool start_block(__m256 d01, __m256 d23, DepthConvention c, std::uint8_t* out, PendingBlock<K>& pending) {
    constexpr QuantFormat f = format_of(K);
    const int background = levels_of_block(d01, d23, c, pending.levels);
    if (background == 16) {
        constexpr std::uint64_t every_weight_background = ~std::uint64_t{0} >> (64 - 16 * f.weight_bits);
        write_block<K>({f.max_level, f.max_level - 1, every_weight_background}, out);
        return false;
    }
    const SurfaceRange r = surface_range(pending.levels);
    if (background > 0 && r.lo == r.hi) {
        // Background plus one value m: encodings chosen so that m decodes exactly (§4).
        const bool zero_level = r.lo == 0;
        write_block<K>({zero_level ? 1 : r.lo, zero_level ? 0 : r.lo - 1, uniform_weights(pending.levels, zero_level ? 0 : f.bg_divisor)}, out);
        return false;
    }
    const bool plain = background == 0;
    pending.block = {plain ? r.lo : r.hi, plain ? r.hi : r.lo, 0};
    pending.out = out;
    return true;
}

// The second half: the nearest weights of blocks started before. Kept apart so
// that the blocks of a batch, independent of each other, overlap in the CPU
// instead of each waiting on its own chain from depths to end points to weights.
template <QuantKind K>
HRR_AVX2 inline void finish_blocks(PendingBlock<K>* pending, int count, DepthConvention c) {
    const std::uint32_t far = far_level(c, format_of(K).max_level);
    for (int i = 0; i < count; ++i) {
        Block& block = pending[i].block;
        block.weights = nearest_weights(pending[i].levels, block.a, block.b, far);
        write_block<K>(block, pending[i].out);
    }
}

template <QuantKind K>
HRR_AVX2 void decode(std::span<const std::uint8_t> in, DepthConvention c, ImageView<float> depth) {
    const std::uint32_t far = far_level(c, format_of(K).max_level);
    const std::uint8_t* block = in.data();
    for (int by = 0; by < depth.height; by += 4)
        for (int bx = 0; bx < depth.width; bx += 4, block += quant_block_bytes) {
            if (by + 4 <= depth.height && bx + 4 <= depth.width) {
                decode_block<K>(block, far, depth.row(by) + bx, depth.stride);
                continue;
            }
            // An edge block: decode whole, keep the pixels inside the tile.
            float tmp[16];
            decode_block<K>(block, far, tmp, 4);
            for (int r = 0; r < 4 && by + r < depth.height; ++r)
                for (int col = 0; col < 4 && bx + col < depth.width; ++col) depth.at(bx + col, by + r) = tmp[4 * r + col];
        }
}

template <QuantKind K>
HRR_AVX2 void encode(ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    constexpr int batch = 16;
    PendingBlock<K> pending[batch];
    int waiting = 0;
    std::uint8_t* block = out.data();
    for (int by = 0; by < depth.height; by += 4)
        for (int bx = 0; bx < depth.width; bx += 4, block += quant_block_bytes) {
            __m256 d01, d23;
            if (by + 4 <= depth.height && bx + 4 <= depth.width) {
                const float* p = depth.row(by) + bx;
                d01 = _mm256_set_m128(_mm_loadu_ps(p + depth.stride), _mm_loadu_ps(p));
                d23 = _mm256_set_m128(_mm_loadu_ps(p + 3 * depth.stride), _mm_loadu_ps(p + 2 * depth.stride));
            } else {
                // An edge block: missing pixels repeat the nearest pixel of the tile.
                alignas(32) float tmp[16];
                for (int r = 0; r < 4; ++r)
                    for (int col = 0; col < 4; ++col)
                        tmp[4 * r + col] = depth.at(std::min(bx + col, depth.width - 1), std::min(by + r, depth.height - 1));
                d01 = _mm256_load_ps(tmp);
                d23 = _mm256_load_ps(tmp + 8);
            }
            if (start_block<K>(d01, d23, c, block, pending[waiting]) && ++waiting == batch) {
                finish_blocks<K>(pending, waiting, c);
                waiting = 0;
            }
        }
    finish_blocks<K>(pending, waiting, c);
}

}  // namespace

void quant_decode_avx2(QuantKind kind, std::span<const std::uint8_t> in, DepthConvention c, ImageView<float> depth) {
    if (kind == QuantKind::q24) decode<QuantKind::q24>(in, c, depth);
    else decode<QuantKind::q16>(in, c, depth);
}

void quant_encode_avx2(QuantKind kind, ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    if (kind == QuantKind::q24) encode<QuantKind::q24>(depth, c, out);
    else encode<QuantKind::q16>(depth, c, out);
}

#else

void quant_decode_avx2(QuantKind, std::span<const std::uint8_t>, DepthConvention, ImageView<float>) {}
void quant_encode_avx2(QuantKind, ImageView<const float>, DepthConvention, std::span<std::uint8_t>) {}

#endif

}  // namespace hrr::protocol::codec::kernels
