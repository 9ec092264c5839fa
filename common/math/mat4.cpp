#include "common/math/mat4.hpp"

#include <algorithm>
#include <utility>

namespace hrr::math {

double determinant(const Mat4& m) {
    // Gaussian elimination with partial pivoting: stable where cofactor
    // expansion cancels catastrophically for badly scaled projections.
    double a[4][4];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) a[r][c] = at(m, r, c);
    double det = 1.0;
    for (int col = 0; col < 4; ++col) {
        int pivot = col;
        for (int r = col + 1; r < 4; ++r)
            if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
        if (a[pivot][col] == 0.0) return 0.0;
        if (pivot != col) {
            for (int c = 0; c < 4; ++c) std::swap(a[pivot][c], a[col][c]);
            det = -det;
        }
        det *= a[col][col];
        for (int r = col + 1; r < 4; ++r) {
            const double f = a[r][col] / a[col][col];
            for (int c = col; c < 4; ++c) a[r][c] -= f * a[col][c];
        }
    }
    return det;
}

std::optional<Mat4> inverse(const Mat4& m) {
    if (is_singular(m)) return std::nullopt;
    double a[4][8];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            a[r][c] = at(m, r, c);
            a[r][c + 4] = r == c ? 1.0 : 0.0;
        }
    for (int col = 0; col < 4; ++col) {
        int pivot = col;
        for (int r = col + 1; r < 4; ++r)
            if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
        if (pivot != col)
            for (int c = 0; c < 8; ++c) std::swap(a[pivot][c], a[col][c]);
        const double p = a[col][col];
        for (int c = 0; c < 8; ++c) a[col][c] /= p;
        for (int r = 0; r < 4; ++r) {
            if (r == col) continue;
            const double f = a[r][col];
            if (f == 0.0) continue;
            for (int c = 0; c < 8; ++c) a[r][c] -= f * a[col][c];
        }
    }
    Mat4 inv{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) at(inv, r, c) = a[r][c + 4];
    if (!all_finite(inv)) return std::nullopt;
    return inv;
}

bool is_singular(const Mat4& m) {
    if (!all_finite(m)) return true;
    // Equilibrate columns, then rows, to a largest magnitude of 1: that leaves
    // singularity unchanged but removes units, so a far/near ratio of 1e9 or a
    // translation of 1e12 is as regular as the identity, while a matrix with two
    // (nearly) dependent rows or columns is not.
    Mat4 s = m;
    for (int c = 0; c < 4; ++c) {
        double largest = 0.0;
        for (int r = 0; r < 4; ++r) largest = std::max(largest, std::abs(at(s, r, c)));
        if (largest == 0.0) return true;
        for (int r = 0; r < 4; ++r) at(s, r, c) /= largest;
    }
    for (int r = 0; r < 4; ++r) {
        double largest = 0.0;
        for (int c = 0; c < 4; ++c) largest = std::max(largest, std::abs(at(s, r, c)));
        if (largest == 0.0) return true;
        for (int c = 0; c < 4; ++c) at(s, r, c) /= largest;
    }
    constexpr double tolerance = 1e-12;
    return !(std::abs(determinant(s)) > tolerance);
}

}  // namespace hrr::math
