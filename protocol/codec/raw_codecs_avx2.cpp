// U24 with AVX2, eight pixels (24 bytes) at a time, the row's last few pixels
// one at a time; the levels are depth_to_level's, bit for bit (depth_levels_avx2.hpp).
#include "protocol/codec/depth_levels_avx2.hpp"
#include "protocol/codec/depth_quant_kernels.hpp"

namespace hrr::protocol::codec::kernels {

#if defined(__x86_64__) || defined(__i386__)

namespace {
void put_u24(std::uint8_t* out, std::uint32_t v) {
    out[0] = static_cast<std::uint8_t>(v);
    out[1] = static_cast<std::uint8_t>(v >> 8);
    out[2] = static_cast<std::uint8_t>(v >> 16);
}
std::uint32_t get_u24(const std::uint8_t* in) { return std::uint32_t(in[0]) | std::uint32_t(in[1]) << 8 | std::uint32_t(in[2]) << 16; }
}  // namespace

HRR_AVX2 void u24_encode_avx2(ImageView<const float> depth, DepthConvention c, std::span<std::uint8_t> out) {
    // Per 128-bit lane: the low three bytes of each of four levels, then twelve contiguous bytes from both lanes.
    const __m256i low_bytes = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1,  //
                                               0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
    const __m256i together = _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 3, 7);
    std::uint8_t* at = out.data();
    const std::uint8_t* end = out.data() + out.size();
    for (int y = 0; y < depth.height; ++y) {
        const float* row = depth.row(y);
        int x = 0;
        // A 32-byte store writes 8 bytes past these 24; the pixels after them overwrite them.
        for (; x + 8 <= depth.width && at + 32 <= end; x += 8, at += 24) {
            __m256i background;
            const __m256i v = to_levels<24>(_mm256_loadu_ps(row + x), c, background);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(at), _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(v, low_bytes), together));
        }
        for (; x < depth.width; ++x, at += 3) put_u24(at, depth_to_level(row[x], c, u24_max));
    }
}

HRR_AVX2 void u24_decode_avx2(std::span<const std::uint8_t> in, ImageView<float> depth) {
    // Bytes 0–11 to the low lane and 12–23 to the high one, then each three bytes widened to a level.
    const __m256i spread = _mm256_setr_epi32(0, 1, 2, 2, 3, 4, 5, 5);
    const __m256i widen = _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1,  //
                                           0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1);
    const std::uint8_t* at = in.data();
    const std::uint8_t* end = in.data() + in.size();
    for (int y = 0; y < depth.height; ++y) {
        float* row = depth.row(y);
        int x = 0;
        // A 32-byte load reads 8 bytes past these 24, inside the input.
        for (; x + 8 <= depth.width && at + 32 <= end; x += 8, at += 24) {
            const __m256i bytes = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(at));
            const __m256i levels = _mm256_shuffle_epi8(_mm256_permutevar8x32_epi32(bytes, spread), widen);
            _mm256_storeu_ps(row + x, to_depth<24>(levels));
        }
        for (; x < depth.width; ++x, at += 3) row[x] = level_to_depth(get_u24(at), u24_max);
    }
}

#else

void u24_encode_avx2(ImageView<const float>, DepthConvention, std::span<std::uint8_t>) {}
void u24_decode_avx2(std::span<const std::uint8_t>, ImageView<float>) {}

#endif

}  // namespace hrr::protocol::codec::kernels
