#pragma once
// Views for the pixel-kernel tests: a 60° square camera looking down −z from
// an eye, in either depth convention, and the window depth of a point on its axis.
#include "common/math/camera.hpp"
#include "common/math/mat4.hpp"
#include "protocol/messages.hpp"

namespace hrr::test {

inline protocol::ViewSpec camera(int size, const math::Vec3& eye, bool reversed, double near = 0.1, double far = 100.0) {
    protocol::ViewSpec s;
    s.width = s.height = std::uint16_t(size);
    s.depth_convention = reversed ? protocol::DepthConvention::reversed : protocol::DepthConvention::standard;
    s.depth_range = reversed ? protocol::DepthRange::zero_to_one : protocol::DepthRange::minus_one_to_one;
    s.projection = math::with_depth_mapping(math::perspective(60, 1, near, far), reversed, reversed);
    s.view = math::look_at(eye, {eye[0], eye[1], eye[2] - 1}, {0, 1, 0});
    return s;
}

// The window depth of a point at distance z in front of `spec`'s eye, on its axis.
inline float depth_at(const protocol::ViewSpec& spec, double z) {
    const math::Mat4 pvm = math::multiply(spec.projection, math::multiply(spec.view, spec.model));
    const math::Mat4 inv_view = *math::inverse(spec.view);
    const math::Vec4 eye = math::transform(inv_view, {0, 0, 0, 1});
    const math::Vec4 clip = math::transform(pvm, {eye[0], eye[1], eye[2] - z, 1});
    const double ndc = clip[2] / clip[3];
    return float(spec.depth_range == protocol::DepthRange::minus_one_to_one ? 0.5 * ndc + 0.5 : ndc);
}

}  // namespace hrr::test
