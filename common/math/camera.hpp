#pragma once
// Camera matrices with OpenGL's conventions, in double precision.

#include <array>

#include "common/math/mat4.hpp"
#include "common/math/vec3.hpp"

namespace hrr::math {

// gluPerspective: eye space to clip space, NDC z in [-1, 1].
Mat4 perspective(double fovy_degrees, double aspect, double near, double far);
// glFrustum: an off-axis frustum, as a screen of a CAVE seen from a tracked eye needs.
Mat4 frustum(double left, double right, double bottom, double top, double near, double far);
// gluLookAt: world to eye space.
Mat4 look_at(const Vec3& eye, const Vec3& centre, const Vec3& up);
Mat4 translation(double x, double y, double z);
// The same frustum with reversed depth in NDC z ∈ [0, 1] (near → 1, far → 0), as
// glClipControl(GL_ZERO_TO_ONE) with a reversed projection gives: z' = (w − z) / 2.
Mat4 reversed_depth(const Mat4& standard_projection);
// An OpenGL projection (NDC z ∈ [−1, 1], near → −1) remapped to a depth
// convention and range of HRR/1's ViewSpec: reversed puts near at 1, far at 0;
// zero_to_one maps NDC z to [0, 1] itself (window depth d = z) instead of d = z/2 + 1/2.
Mat4 with_depth_mapping(const Mat4& gl_projection, bool reversed, bool zero_to_one);
// Rotation by `degrees` about `axis` (right-handed) through `centre`.
Mat4 rotation_about(const Vec3& centre, const Vec3& axis, double degrees);

}  // namespace hrr::math
