#pragma once
// Window depth → integer levels and back (PROTOCOL.md §4), shared by U24,
// QUANT24 and QUANT16, and by the vector kernels, which must agree bit for bit.
//
// A pixel is background when its depth equals the far value of its view's
// convention exactly (1.0 standard, 0.0 reversed). Background maps to the far
// level (all ones, or 0); every other depth is clamped one level short of it,
// so no surface turns into background and no background into surface.
//
// Non-finite and out-of-range input, by rule:
//   NaN           → background (there is no surface to show; local content wins)
//   below 0, −inf → clamped to 0, then treated as any surface depth
//   above 1, +inf → clamped to 1, then treated as any surface depth
// so a standard-convention +inf is a surface one level short of far, never background.

#include <cmath>
#include <cstdint>

#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

constexpr std::uint32_t u24_max = (1u << 24) - 1;
constexpr std::uint32_t u16_max = (1u << 16) - 1;

constexpr float far_depth(DepthConvention c) { return c == DepthConvention::standard ? 1.0f : 0.0f; }
constexpr std::uint32_t far_level(DepthConvention c, std::uint32_t max_level) {
    return c == DepthConvention::standard ? max_level : 0u;
}

inline bool is_background(float d, DepthConvention c) { return d == far_depth(c) || std::isnan(d); }

inline std::uint32_t depth_to_level(float d, DepthConvention c, std::uint32_t max_level) {
    if (is_background(d, c)) return far_level(c, max_level);
    const float clamped = d < 0.0f ? 0.0f : (d > 1.0f ? 1.0f : d);
    // Exact in double (24-bit mantissa × 24-bit level count), then rounded half up.
    auto v = static_cast<std::uint32_t>(static_cast<double>(clamped) * max_level + 0.5);
    if (c == DepthConvention::standard) return v < max_level ? v : max_level - 1;
    return v > 0 ? v : 1u;
}

// IEEE single-precision division, correctly rounded: every decoder gets the same float.
inline float level_to_depth(std::uint32_t v, std::uint32_t max_level) {
    return static_cast<float>(v) / static_cast<float>(max_level);
}

}  // namespace hrr::protocol::codec
