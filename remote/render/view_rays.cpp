#include "remote/render/view_rays.hpp"
#include "views/depth_convention.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrr::remote {

using math::Mat4;
using math::Vec4;
using protocol::DepthConvention;
using protocol::DepthRange;

std::optional<ViewRays> ViewRays::create(const protocol::ViewSpec& view) {
    ViewRays r;
    r.view_ = view;
    r.model_view_ = math::multiply(view.view, view.model);
    r.pvm_ = math::multiply(view.projection, r.model_view_);
    const auto inverse = math::inverse(r.pvm_);
    if (!inverse) return std::nullopt;
    r.inverse_pvm_ = *inverse;
    // NDC z of the near and far planes: the convention says which end is near.
    r.near_ndc_ = views::near_ndc_z(view);
    r.far_ndc_ = views::far_ndc_z(view);
    return r;
}

Ray ViewRays::ray(double x, double y) const {
    const double ndc_x = views::ndc_x(x, view_.width);
    const double ndc_y = views::ndc_y(y, view_.height);
    const Vec4 near = math::transform(inverse_pvm_, Vec4{ndc_x, ndc_y, near_ndc_, 1.0});
    const Vec4 far = math::transform(inverse_pvm_, Vec4{ndc_x, ndc_y, far_ndc_, 1.0});
    Ray ray{};
    for (int i = 0; i < 3; ++i) ray.origin[i] = near[i] / near[3];
    // An infinite far plane unprojects to a point at infinity (w = 0): a direction.
    const double extent = std::max({std::abs(far[0]), std::abs(far[1]), std::abs(far[2])});
    if (std::abs(far[3]) <= 1e-12 * extent) {
        // The direction of the homogeneous point, oriented away from the near point.
        const double sign = far[3] < 0 ? -1.0 : 1.0;
        for (int i = 0; i < 3; ++i) ray.direction[i] = sign * far[i];
        ray.t_far = std::numeric_limits<double>::infinity();
    } else {
        for (int i = 0; i < 3; ++i) ray.direction[i] = far[i] / far[3] - ray.origin[i];
        ray.t_far = 1.0;
    }
    return ray;
}

std::optional<float> ViewRays::window_depth(const std::array<double, 3>& p) const {
    const Vec4 clip = math::transform(pvm_, Vec4{p[0], p[1], p[2], 1.0});
    if (!(clip[3] > 0.0)) return std::nullopt;  // behind the eye
    const double ndc_z = clip[2] / clip[3];
    if (ndc_z < views::lowest_ndc_z(view_.depth_range) || ndc_z > 1.0) return std::nullopt;
    return static_cast<float>(views::window_depth(view_.depth_range, ndc_z));
}

}  // namespace hrr::remote
