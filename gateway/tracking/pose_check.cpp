#include "gateway/tracking/pose_check.hpp"

#include <cmath>

namespace hrr::gateway::tracking {

namespace {
constexpr double orthonormal_tolerance = 1e-3;
constexpr double farthest_m = 1000;  // CONFIG.md §4: a tracker reports nothing beyond a kilometre

std::optional<math::Mat4> reject(std::string* why, const char* reason) {
    if (why) *why = reason;
    return std::nullopt;
}
}  // namespace

bool within_room_limit(const math::Mat4& pose) {
    return math::all_finite(pose) && std::sqrt(pose[12] * pose[12] + pose[13] * pose[13] + pose[14] * pose[14]) <= farthest_m;
}

std::optional<math::Mat4> checked_pose(const std::array<double, 9>& r, const std::array<double, 3>& p, std::string* why) {
    for (double v : r)
        if (!std::isfinite(v)) return reject(why, "rotation is not finite");
    for (double v : p)
        if (!std::isfinite(v)) return reject(why, "position is not finite");
    if (std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) > farthest_m) return reject(why, "position is farther than 1 km from the origin");
    // RᵀR − I, column by column (r is column-major: column c is r[3c .. 3c+2]).
    double worst = 0;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double dot = 0;
            for (int k = 0; k < 3; ++k) dot += r[std::size_t(3 * a + k)] * r[std::size_t(3 * b + k)];
            worst = std::max(worst, std::abs(dot - (a == b ? 1.0 : 0.0)));
        }
    if (worst > orthonormal_tolerance) {
        if (why) *why = "rotation is not orthonormal (|RtR - I| = " + std::to_string(worst) + ")";
        return std::nullopt;
    }
    const double det = r[0] * (r[4] * r[8] - r[7] * r[5]) - r[3] * (r[1] * r[8] - r[7] * r[2]) + r[6] * (r[1] * r[5] - r[4] * r[2]);
    if (det <= 0) return reject(why, "rotation is a reflection (det R < 0)");
    math::Mat4 m = math::identity();
    for (int c = 0; c < 3; ++c)
        for (int row = 0; row < 3; ++row) math::at(m, row, c) = r[std::size_t(3 * c + row)];
    for (int row = 0; row < 3; ++row) math::at(m, row, 3) = p[std::size_t(row)];
    return m;
}

std::optional<math::Mat4> checked_pose(std::span<const double, 16> m, std::string* why) {
    for (double v : m)
        if (!std::isfinite(v)) return reject(why, "matrix is not finite");
    if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1) return reject(why, "matrix's last row is not 0 0 0 1");
    return checked_pose(std::array<double, 9>{m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}, std::array<double, 3>{m[12], m[13], m[14]},
                        why);
}

}  // namespace hrr::gateway::tracking
