#include "views/head_pose.hpp"

#include <algorithm>
#include <cmath>

#include "common/math/camera.hpp"

namespace hrr::views {

using namespace math;

HeadPose static_head(const config::TrackingConfig& t) {
    return {multiply(translation(t.head[0], t.head[1], t.head[2]), rotation_about({0, 0, 0}, {0, 1, 0}, t.head_yaw_deg))};
}

Eyes eyes_of(const HeadPose& pose, const Vec3& offset, double separation) {
    const Mat4& m = pose.head_to_room;
    const Vec4 mid = transform(m, {offset[0], offset[1], offset[2], 1});
    Eyes e;
    e.middle = {mid[0], mid[1], mid[2]};
    e.head_x = unit(Vec3{at(m, 0, 0), at(m, 1, 0), at(m, 2, 0)});
    e.head_y = unit(Vec3{at(m, 0, 1), at(m, 1, 1), at(m, 2, 1)});
    e.head_z = unit(Vec3{at(m, 0, 2), at(m, 1, 2), at(m, 2, 2)});
    e.left = e.middle - (0.5 * separation) * e.head_x;
    e.right = e.middle + (0.5 * separation) * e.head_x;
    return e;
}

bool moved_beyond(const Mat4& a, const Mat4& b, double min_move_m, double min_turn_deg) {
    const Vec3 moved{at(a, 0, 3) - at(b, 0, 3), at(a, 1, 3) - at(b, 1, 3), at(a, 2, 3) - at(b, 2, 3)};
    if (norm(moved) >= min_move_m) return true;
    // The angle of the relative rotation Rₐᵀ·R_b: trace = 1 + 2 cos θ.
    double trace = 0;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) trace += at(a, k, i) * at(b, k, i);
    const double angle = std::acos(std::clamp((trace - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
    return angle >= min_turn_deg;
}

}  // namespace hrr::views
