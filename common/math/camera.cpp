#include "common/math/camera.hpp"

#include <cmath>

namespace hrr::math {

Mat4 perspective(double fovy_degrees, double aspect, double near, double far) {
    const double top = near * std::tan(fovy_degrees * M_PI / 360.0), right = top * aspect;
    return frustum(-right, right, -top, top, near, far);
}

Mat4 frustum(double l, double r, double b, double t, double n, double f) {
    Mat4 p{};
    at(p, 0, 0) = 2 * n / (r - l);
    at(p, 1, 1) = 2 * n / (t - b);
    at(p, 0, 2) = (r + l) / (r - l);
    at(p, 1, 2) = (t + b) / (t - b);
    at(p, 2, 2) = -(f + n) / (f - n);
    at(p, 2, 3) = -2 * f * n / (f - n);
    at(p, 3, 2) = -1;
    return p;
}

Mat4 look_at(const Vec3& eye, const Vec3& centre, const Vec3& up) {
    const Vec3 f = unit(centre - eye);
    const Vec3 s = unit(cross(f, up));
    const Vec3 u = cross(s, f);
    Mat4 m = identity();
    for (int i = 0; i < 3; ++i) {
        at(m, 0, i) = s[std::size_t(i)];
        at(m, 1, i) = u[std::size_t(i)];
        at(m, 2, i) = -f[std::size_t(i)];
    }
    at(m, 0, 3) = -dot(s, eye);
    at(m, 1, 3) = -dot(u, eye);
    at(m, 2, 3) = dot(f, eye);
    return m;
}

Mat4 translation(double x, double y, double z) {
    Mat4 m = identity();
    at(m, 0, 3) = x;
    at(m, 1, 3) = y;
    at(m, 2, 3) = z;
    return m;
}

Mat4 reversed_depth(const Mat4& p) {
    Mat4 r = p;
    for (int c = 0; c < 4; ++c) at(r, 2, c) = 0.5 * (at(p, 3, c) - at(p, 2, c));
    return r;
}

Mat4 with_depth_mapping(const Mat4& p, bool reversed, bool zero_to_one) {
    if (reversed && zero_to_one) return reversed_depth(p);
    Mat4 r = p;
    for (int c = 0; c < 4; ++c) {
        if (reversed) at(r, 2, c) = -at(p, 2, c);                                  // z' = −z: near → 1, far → −1
        else if (zero_to_one) at(r, 2, c) = 0.5 * (at(p, 2, c) + at(p, 3, c));    // z' = (z + w) / 2
    }
    return r;
}

Mat4 rotation_about(const Vec3& centre, const Vec3& axis, double degrees) {
    const Vec3 a = unit(axis);
    const double r = degrees * M_PI / 180.0, c = std::cos(r), s = std::sin(r), t = 1 - c;
    Mat4 m = identity();
    at(m, 0, 0) = t * a[0] * a[0] + c;
    at(m, 0, 1) = t * a[0] * a[1] - s * a[2];
    at(m, 0, 2) = t * a[0] * a[2] + s * a[1];
    at(m, 1, 0) = t * a[0] * a[1] + s * a[2];
    at(m, 1, 1) = t * a[1] * a[1] + c;
    at(m, 1, 2) = t * a[1] * a[2] - s * a[0];
    at(m, 2, 0) = t * a[0] * a[2] - s * a[1];
    at(m, 2, 1) = t * a[1] * a[2] + s * a[0];
    at(m, 2, 2) = t * a[2] * a[2] + c;
    return multiply(translation(centre[0], centre[1], centre[2]), multiply(m, translation(-centre[0], -centre[1], -centre[2])));
}

}  // namespace hrr::math
