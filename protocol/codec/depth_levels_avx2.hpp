#pragma once
// depth_to_level (depth_levels.hpp) for eight pixels at once with AVX2: what
// the U24, QUANT24 and QUANT16 kernels share. Include only from files whose
// callers are compiled for AVX2 (HRR_AVX2) and checked with have_avx2().
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>

#include "protocol/codec/depth_levels.hpp"

#define HRR_AVX2 __attribute__((target("avx2")))

namespace hrr::protocol::codec::kernels {

// v = ⌊d·(2ⁿ − 1) + ½⌋ exactly, in single precision and without a division:
// u = d·2ⁿ is exact, and so are I = ⌊u⌋ and F = u − I, so
//   d·(2ⁿ − 1) + ½ = I + (F − d + ½)   with F − d + ½ in [−½, 3/2):
// the level is I − 1 where F + ½ < d, I + 1 where F − ½ ≥ d, else I. F ± ½ are
// exact wherever either comparison could go both ways (u ≥ 1, or F ≥ ¼), so
// the result is the reference's, bit for bit (tested on every special value).
template <unsigned level_bits>
HRR_AVX2 inline __m256i to_levels(__m256 d, DepthConvention c, __m256i& background) {
    constexpr std::uint32_t max_level = (1u << level_bits) - 1;
    const __m256 bg = _mm256_or_ps(_mm256_cmp_ps(d, _mm256_set1_ps(far_depth(c)), _CMP_EQ_OQ), _mm256_cmp_ps(d, d, _CMP_UNORD_Q));
    const __m256 x = _mm256_min_ps(_mm256_max_ps(d, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
    const __m256 u = _mm256_mul_ps(x, _mm256_set1_ps(float(1u << level_bits)));
    const __m256 whole = _mm256_floor_ps(u);
    const __m256 fraction = _mm256_sub_ps(u, whole);
    const __m256 half = _mm256_set1_ps(0.5f);
    const __m256i one_below = _mm256_castps_si256(_mm256_cmp_ps(_mm256_add_ps(fraction, half), x, _CMP_LT_OQ));
    const __m256i one_above = _mm256_castps_si256(_mm256_cmp_ps(_mm256_sub_ps(fraction, half), x, _CMP_GE_OQ));
    // The masks are −1 where true.
    __m256i v = _mm256_sub_epi32(_mm256_add_epi32(_mm256_cvttps_epi32(whole), one_below), one_above);
    // Surface stays one level short of the far level (depth_levels.hpp).
    v = c == DepthConvention::standard ? _mm256_min_epu32(v, _mm256_set1_epi32(int(max_level - 1)))
                                       : _mm256_max_epu32(v, _mm256_set1_epi32(1));
    background = _mm256_castps_si256(bg);
    return _mm256_blendv_epi8(v, _mm256_set1_epi32(int(far_level(c, max_level))), background);
}

// level_to_depth for eight levels: one IEEE single-precision division, as the scalar code.
template <unsigned level_bits>
HRR_AVX2 inline __m256 to_depth(__m256i levels) {
    return _mm256_div_ps(_mm256_cvtepi32_ps(levels), _mm256_set1_ps(float((1u << level_bits) - 1)));
}

}  // namespace hrr::protocol::codec::kernels
#endif
