// QUANT24 with AVX2, one 4×4 block at a time: pixels 0–7 (rows 0–1) in one
// register, 8–15 (rows 2–3) in another. Every operation mirrors the scalar
// reference (depth_quant.cpp), so the bytes and floats are the same.
#include <immintrin.h>

#include <algorithm>
#include <cstring>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant.hpp"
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

#define HRR_AVX2 __attribute__((target("avx2")))

namespace {

// The eight decoded levels of a block, f(0..7), as QUANT24's formulas give them.
HRR_AVX2 inline __m256i level_table(std::uint32_t a, std::uint32_t b, std::uint32_t far) {
    const __m256i w = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const bool plain = a <= b;
    const std::uint32_t base = plain ? a : b;
    const std::uint32_t span = plain ? b - a : a - b;
    const double divisor = plain ? 7.0 : 6.0;
    // span·w + 3 < 2^27: exact in double, and floor(x / d) of an integer x is exact too.
    const __m256i x = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_set1_epi32(int(span)), w), _mm256_set1_epi32(3));
    const __m256d d = _mm256_set1_pd(divisor);
    const __m128i lo = _mm256_cvttpd_epi32(_mm256_floor_pd(_mm256_div_pd(_mm256_cvtepi32_pd(_mm256_castsi256_si128(x)), d)));
    const __m128i hi = _mm256_cvttpd_epi32(_mm256_floor_pd(_mm256_div_pd(_mm256_cvtepi32_pd(_mm256_extracti128_si256(x, 1)), d)));
    __m256i table = _mm256_add_epi32(_mm256_set_m128i(hi, lo), _mm256_set1_epi32(int(base)));
    if (!plain) table = _mm256_blend_epi32(table, _mm256_set1_epi32(int(far)), 0x80);
    return table;
}

HRR_AVX2 inline __m256 to_depth(__m256i levels) {
    return _mm256_div_ps(_mm256_cvtepi32_ps(levels), _mm256_set1_ps(static_cast<float>(u24_max)));
}

HRR_AVX2 inline void decode_block(const std::uint8_t* block, std::uint32_t far, float* out, std::ptrdiff_t stride) {
    std::uint64_t lo8;
    std::uint32_t hi4;
    std::memcpy(&lo8, block, 8);
    std::memcpy(&hi4, block + 8, 4);
    const auto a = static_cast<std::uint32_t>(lo8 & 0xFFFFFF);
    const auto b = static_cast<std::uint32_t>((lo8 >> 24) & 0xFFFFFF);
    const std::uint64_t weights = (lo8 >> 48) | (std::uint64_t{hi4} << 16);
    const __m256 table = to_depth(level_table(a, b, far));
    const __m256i shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
    const __m256i seven = _mm256_set1_epi32(7);
    const __m256i w01 = _mm256_and_si256(_mm256_srlv_epi32(_mm256_set1_epi32(int(weights & 0xFFFFFF)), shifts), seven);
    const __m256i w23 = _mm256_and_si256(_mm256_srlv_epi32(_mm256_set1_epi32(int(weights >> 24)), shifts), seven);
    const __m256 rows01 = _mm256_permutevar8x32_ps(table, w01);
    const __m256 rows23 = _mm256_permutevar8x32_ps(table, w23);
    _mm_storeu_ps(out, _mm256_castps256_ps128(rows01));
    _mm_storeu_ps(out + stride, _mm256_extractf128_ps(rows01, 1));
    _mm_storeu_ps(out + 2 * stride, _mm256_castps256_ps128(rows23));
    _mm_storeu_ps(out + 3 * stride, _mm256_extractf128_ps(rows23, 1));
}

// depth_to_level for eight pixels, with the same double arithmetic as the scalar code.
HRR_AVX2 inline __m256i to_levels(__m256 d, DepthConvention c, __m256i& background) {
    const __m256 far = _mm256_set1_ps(far_depth(c));
    const __m256 bg = _mm256_or_ps(_mm256_cmp_ps(d, far, _CMP_EQ_OQ), _mm256_cmp_ps(d, d, _CMP_UNORD_Q));
    const __m256 clamped = _mm256_min_ps(_mm256_max_ps(d, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
    const __m256d scale = _mm256_set1_pd(double(u24_max)), half = _mm256_set1_pd(0.5);
    const __m128i lo = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(clamped)), scale), half));
    const __m128i hi = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(clamped, 1)), scale), half));
    __m256i v = _mm256_set_m128i(hi, lo);
    v = c == DepthConvention::standard ? _mm256_min_epu32(v, _mm256_set1_epi32(int(u24_max - 1)))
                                       : _mm256_max_epu32(v, _mm256_set1_epi32(1));
    background = _mm256_castps_si256(bg);
    return _mm256_blendv_epi8(v, _mm256_set1_epi32(int(far_level(c, u24_max))), background);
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

// Nearest weight: the count of doubled midpoints f(k) + f(k+1), k < top, below 2v.
HRR_AVX2 inline __m256i weights_for(__m256i v, const __m256i (&midpoints)[7], int top) {
    const __m256i twice = _mm256_add_epi32(v, v);
    __m256i w = _mm256_setzero_si256();
    for (int k = 0; k < top; ++k) w = _mm256_sub_epi32(w, _mm256_cmpgt_epi32(twice, midpoints[k]));
    return w;
}

HRR_AVX2 inline void encode_block(__m256 d01, __m256 d23, DepthConvention c, std::uint8_t* out) {
    const std::uint32_t far = far_level(c, u24_max);
    __m256i bg01, bg23;
    const __m256i v01 = to_levels(d01, c, bg01);
    const __m256i v23 = to_levels(d23, c, bg23);
    const int background = __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(bg01)))) +
                           __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(bg23))));
    const __m256i ones = _mm256_set1_epi32(-1), zero = _mm256_setzero_si256();
    const std::uint32_t lo = std::min(horizontal_min(_mm256_blendv_epi8(v01, ones, bg01)),
                                      horizontal_min(_mm256_blendv_epi8(v23, ones, bg23)));
    const std::uint32_t hi = std::max(horizontal_max(_mm256_blendv_epi8(v01, zero, bg01)),
                                      horizontal_max(_mm256_blendv_epi8(v23, zero, bg23)));
    std::uint32_t a, b;
    __m256i w01, w23;
    const __m256i seven = _mm256_set1_epi32(7);
    if (background == 16) {
        a = u24_max;
        b = u24_max - 1;
        w01 = w23 = seven;
    } else if (background > 0 && lo == hi) {
        const bool zero_level = lo == 0;
        a = zero_level ? 1 : lo;
        b = zero_level ? 0 : lo - 1;
        const __m256i surface = _mm256_set1_epi32(zero_level ? 0 : 6);
        w01 = _mm256_blendv_epi8(surface, seven, bg01);
        w23 = _mm256_blendv_epi8(surface, seven, bg23);
    } else {
        const bool plain = background == 0;
        a = plain ? lo : hi;
        b = plain ? hi : lo;
        alignas(32) std::uint32_t f[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(f), level_table(a, b, far));
        __m256i midpoints[7];
        for (int k = 0; k < 7; ++k) midpoints[k] = _mm256_set1_epi32(int(f[k] + f[k + 1]));
        const int top = plain ? 7 : 6;
        w01 = weights_for(v01, midpoints, top);
        w23 = weights_for(v23, midpoints, top);
        if (!plain) {
            w01 = _mm256_blendv_epi8(w01, seven, bg01);
            w23 = _mm256_blendv_epi8(w23, seven, bg23);
        }
    }
    const __m256i shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
    const std::uint64_t weights = std::uint64_t{horizontal_or(_mm256_sllv_epi32(w01, shifts))} |
                                  (std::uint64_t{horizontal_or(_mm256_sllv_epi32(w23, shifts))} << 24);
    const std::uint64_t lo8 = std::uint64_t{a} | (std::uint64_t{b} << 24) | (weights << 48);
    const auto hi4 = static_cast<std::uint32_t>(weights >> 16);
    std::memcpy(out, &lo8, 8);
    std::memcpy(out + 8, &hi4, 4);
}

}  // namespace

HRR_AVX2 void quant24_decode_avx2(std::span<const std::uint8_t> in, DepthConvention c, ImageView<float> depth) {
    const std::uint32_t far = far_level(c, u24_max);
    const std::uint8_t* block = in.data();
    for (int by = 0; by < depth.height; by += 4)
        for (int bx = 0; bx < depth.width; bx += 4, block += quant_block_bytes) {
            if (by + 4 <= depth.height && bx + 4 <= depth.width) {
                decode_block(block, far, depth.row(by) + bx, depth.stride);
                continue;
            }
            // An edge block: decode whole, keep the pixels inside the tile.
            float tmp[16];
            decode_block(block, far, tmp, 4);
            for (int r = 0; r < 4 && by + r < depth.height; ++r)
                for (int col = 0; col < 4 && bx + col < depth.width; ++col) depth.at(bx + col, by + r) = tmp[4 * r + col];
        }
}

HRR_AVX2 void quant24_encode_avx2(ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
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
            encode_block(d01, d23, c, block);
        }
}

#else

void quant24_decode_avx2(std::span<const std::uint8_t>, DepthConvention, ImageView<float>) {}
void quant24_encode_avx2(ImageView<const float>, DepthConvention, std::span<std::uint8_t>) {}

#endif

}  // namespace hrr::protocol::codec::kernels
