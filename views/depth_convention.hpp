#pragma once
// One place for how a view's depth is written (PROTOCOL.md ViewSpec: depth_convention, depth_range): the
// config's words mapped to the wire's, and window depth (OpenGL's glDepthRange(0, 1)) against NDC z. The
// render server, the nodes' reprojection (CPU and GL) and their local layer all convert through these, so
// a change of convention cannot reach one of them and not the others.

#include "common/config/cluster_config.hpp"
#include "protocol/messages.hpp"

namespace hrr::views {

constexpr protocol::DepthRange to_protocol(config::DepthRange r) {
    return r == config::DepthRange::zero_to_one ? protocol::DepthRange::zero_to_one : protocol::DepthRange::minus_one_to_one;
}
constexpr protocol::DepthConvention to_protocol(config::DepthConvention c) {
    return c == config::DepthConvention::reversed ? protocol::DepthConvention::reversed : protocol::DepthConvention::standard;
}

// NDC z = scale · window depth + offset: −1..1 is stored as (z + 1)/2, 0..1 as it is.
struct WindowToNdc {
    double scale, offset;
};
constexpr WindowToNdc window_to_ndc(protocol::DepthRange r) {
    return r == protocol::DepthRange::minus_one_to_one ? WindowToNdc{2.0, -1.0} : WindowToNdc{1.0, 0.0};
}
constexpr double window_depth(protocol::DepthRange r, double ndc_z) {
    const WindowToNdc m = window_to_ndc(r);
    return (ndc_z - m.offset) / m.scale;
}
// The lower end of NDC z (the upper is 1): the near plane's in the standard convention, the far plane's in the reversed.
constexpr double lowest_ndc_z(protocol::DepthRange r) { return window_to_ndc(r).offset; }
// NDC z of the near and the far plane.
constexpr double near_ndc_z(const protocol::ViewSpec& v) {
    return v.depth_convention == protocol::DepthConvention::standard ? lowest_ndc_z(v.depth_range) : 1.0;
}
constexpr double far_ndc_z(const protocol::ViewSpec& v) {
    return v.depth_convention == protocol::DepthConvention::standard ? 1.0 : lowest_ndc_z(v.depth_range);
}

// Viewport: NDC x, y → window pixels of a w × h image whose rows run top first.
constexpr double window_x(double ndc_x, double width) { return 0.5 * (ndc_x + 1.0) * width; }
constexpr double window_y(double ndc_y, double height) { return 0.5 * (1.0 - ndc_y) * height; }
// And back, at a pixel's position x, y (its centre is +0.5).
constexpr double ndc_x(double x, double width) { return 2.0 * x / width - 1.0; }
constexpr double ndc_y(double y, double height) { return 1.0 - 2.0 * y / height; }

}  // namespace hrr::views
