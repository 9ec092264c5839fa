#pragma once
// 4x4 double-precision matrices, column-major with OpenGL conventions: element
// (row r, column c) lives at index c * 4 + r, exactly as HRR/1 puts them on the wire.
// Double precision end to end; pixel kernels convert to float only after the
// per-view matrices have been combined.

#include <array>
#include <cmath>
#include <cstddef>
#include <optional>

namespace hrr::math {

using Mat4 = std::array<double, 16>;

constexpr double at(const Mat4& m, int row, int col) { return m[static_cast<std::size_t>(col * 4 + row)]; }
constexpr double& at(Mat4& m, int row, int col) { return m[static_cast<std::size_t>(col * 4 + row)]; }

constexpr Mat4 identity() {
    return Mat4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

constexpr Mat4 multiply(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            double sum = 0.0;
            for (int k = 0; k < 4; ++k) sum += at(a, row, k) * at(b, k, col);
            at(r, row, col) = sum;
        }
    return r;
}

inline bool all_finite(const Mat4& m) {
    for (double v : m)
        if (!std::isfinite(v)) return false;
    return true;
}

double determinant(const Mat4& m);

using Vec4 = std::array<double, 4>;
constexpr Vec4 transform(const Mat4& m, const Vec4& v) {
    Vec4 r{};
    for (int row = 0; row < 4; ++row)
        r[static_cast<std::size_t>(row)] =
            at(m, row, 0) * v[0] + at(m, row, 1) * v[1] + at(m, row, 2) * v[2] + at(m, row, 3) * v[3];
    return r;
}

// Inverse by Gauss-Jordan elimination with partial pivoting; nullopt when singular (is_singular).
std::optional<Mat4> inverse(const Mat4& m);

// True when m is singular up to double rounding, judged free of units (see the
// .cpp): far/near ratios of 1e9 and translations of 1e12 stay regular.
bool is_singular(const Mat4& m);

}  // namespace hrr::math
