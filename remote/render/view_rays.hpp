#pragma once
// Primary rays and window depth for one ViewSpec, in double precision: the
// pixel-to-ray and point-to-depth maps that make a ray-cast depth buffer equal
// to what OpenGL would have written for the same matrices, so reprojection on
// the display side is exact. Pure math, no renderer: tested on its own.

#include <array>
#include <optional>

#include "common/math/mat4.hpp"
#include "protocol/messages.hpp"

namespace hrr::remote {

struct Ray {
    std::array<double, 3> origin;     // on the near plane, in model (object) coordinates
    std::array<double, 3> direction;  // towards the far plane point of the pixel
    double t_far;                     // 1 reaches the far plane; infinity for an infinite far plane
};

class ViewRays {
public:
    // nullopt when projection·view·model cannot be inverted.
    static std::optional<ViewRays> create(const protocol::ViewSpec& view);

    // Pixel centres are at (x + 0.5, y + 0.5); rows run top to bottom as on the wire.
    Ray ray(double x, double y) const;
    // Window depth of a point in model coordinates, as glDepthRange(0, 1) with the view's depth_range.
    // Returns nullopt outside the clip volume's depth range (OpenGL would clip it).
    std::optional<float> window_depth(const std::array<double, 3>& point) const;

    const math::Mat4& model_view() const { return model_view_; }

private:
    math::Mat4 pvm_{};
    math::Mat4 inverse_pvm_{};
    math::Mat4 model_view_{};
    protocol::ViewSpec view_;
    double near_ndc_ = -1, far_ndc_ = 1;
};

}  // namespace hrr::remote
