#pragma once
// Kooima's generalized perspective projection (CONFIG.md §2): the view and
// projection with which an eye at `eye` sees a screen rectangle, in double
// precision. r, u, n are the screen's right, up and normal axes (n towards
// the viewer); view = R·T(−eye) with R's rows r, u, n; projection = the
// off-axis frustum of the corners, near and far along −n.

#include <optional>

#include "common/math/mat4.hpp"
#include "common/math/vec3.hpp"

namespace hrr::math {

struct ScreenRect {
    Vec3 bottom_left, bottom_right, top_left;
    Vec3 right() const { return unit(bottom_right - bottom_left); }
    Vec3 up() const { return unit(top_left - bottom_left); }
    Vec3 normal() const { return unit(cross(bottom_right - bottom_left, top_left - bottom_left)); }
    Vec3 top_right() const { return bottom_right + (top_left - bottom_left); }
    Vec3 centre() const { return bottom_left + 0.5 * ((bottom_right - bottom_left) + (top_left - bottom_left)); }
};

struct ViewMatrices {
    Mat4 view;        // room → eye space
    Mat4 projection;  // eye space → clip space, OpenGL's NDC z ∈ [−1, 1]
};

// nullopt when the eye is on or behind the screen's plane (no frustum exists),
// or the rectangle is degenerate.
std::optional<ViewMatrices> off_axis_view(const ScreenRect& screen, const Vec3& eye, double near, double far);

}  // namespace hrr::math
