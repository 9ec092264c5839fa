#include "common/math/off_axis.hpp"

#include "common/math/camera.hpp"

namespace hrr::math {

std::optional<ViewMatrices> off_axis_view(const ScreenRect& s, const Vec3& eye, double near, double far) {
    const Vec3 across = s.bottom_right - s.bottom_left, up_edge = s.top_left - s.bottom_left;
    if (norm(across) <= 0 || norm(up_edge) <= 0 || norm(cross(across, up_edge)) <= 0) return std::nullopt;
    const Vec3 r = s.right(), u = s.up(), n = s.normal();
    const Vec3 to_bl = s.bottom_left - eye, to_br = s.bottom_right - eye, to_tl = s.top_left - eye;
    const double distance = -dot(to_bl, n);  // from the eye to the screen's plane, along −n
    if (!(distance > 0)) return std::nullopt;
    const double scale = near / distance;
    ViewMatrices m;
    m.projection = frustum(dot(r, to_bl) * scale, dot(r, to_br) * scale, dot(u, to_bl) * scale, dot(u, to_tl) * scale, near, far);
    m.view = identity();
    for (int c = 0; c < 3; ++c) {
        at(m.view, 0, c) = r[std::size_t(c)];
        at(m.view, 1, c) = u[std::size_t(c)];
        at(m.view, 2, c) = n[std::size_t(c)];
    }
    at(m.view, 0, 3) = -dot(r, eye);
    at(m.view, 1, 3) = -dot(u, eye);
    at(m.view, 2, 3) = -dot(n, eye);
    return m;
}

}  // namespace hrr::math
