#include "views/view_planner.hpp"

#include <algorithm>
#include <cmath>

#include "common/math/camera.hpp"
#include "views/depth_convention.hpp"

namespace hrr::views {

using namespace math;
using config::Layout;

namespace {

std::uint16_t scaled(int pixels, double scale) { return static_cast<std::uint16_t>(std::clamp<long>(std::lround(pixels * scale), 1, 16384)); }

protocol::ViewSpec base_spec(const config::ClusterConfig& c, const HeadPose& pose, const Mat4& navigation) {
    protocol::ViewSpec s;
    s.depth_convention = to_protocol(c.views.depth_convention);
    s.depth_range = to_protocol(c.views.depth_range);
    s.model = multiply(navigation, c.scene.to_room);
    s.head = pose.head_to_room;
    return s;
}

const Vec3& position_of(protocol::Eye eye, const Eyes& eyes) {
    return eye == protocol::Eye::left ? eyes.left : eye == protocol::Eye::right ? eyes.right : eyes.middle;
}

// The rectangle grown by band[0] of its w pixels on the left and right and band[1] of its h at the top and
// bottom, in its own plane: the pixels keep their size, so the frustum widens by exactly those pixels.
ScreenRect grown(const ScreenRect& r, const std::array<int, 2>& band, int w, int h) {
    if (band[0] == 0 && band[1] == 0) return r;
    const Vec3 across = (double(band[0]) / w) * (r.bottom_right - r.bottom_left), up = (double(band[1]) / h) * (r.top_left - r.bottom_left);
    return {r.bottom_left - across - up, r.bottom_right + across - up, r.top_left - across + up};
}

void plan_screens(const config::ClusterConfig& c, const Eyes& eyes, const protocol::ViewSpec& base, ViewPlan& plan) {
    std::uint16_t id = 0;
    for (std::size_t i = 0; i < c.screens.size(); ++i) {
        const config::ScreenConfig& screen = c.screens[i];
        const ScreenRect rect{screen.bottom_left, screen.bottom_right, screen.top_left};
        const int w = scaled(screen.size[0], c.views.scale), h = scaled(screen.size[1], c.views.scale);
        const std::array<int, 2> band = guard_band_pixels(c, w, h);
        for (const protocol::Eye eye : eyes_of_screen(screen.eye)) {
            const Vec3& position = position_of(eye, eyes);
            const std::uint16_t view_id = id++;  // the id stays the screen's even when this view is left out
            const auto m = off_axis_view(grown(rect, band, w, h), position, c.views.near_m, c.views.far_m);
            if (!m) {
                if (plan.screens_not_visible.empty() || plan.screens_not_visible.back() != int(i)) plan.screens_not_visible.push_back(int(i));
                continue;
            }
            PlannedView v{base, int(i), std::nullopt};
            v.spec.view_id = view_id;
            v.spec.eye = eye;
            v.spec.width = std::uint16_t(w + 2 * band[0]);
            v.spec.height = std::uint16_t(h + 2 * band[1]);
            v.spec.view = m->view;
            v.spec.projection = configured_projection(c.views, m->projection);
            plan.views.push_back(v);
        }
    }
}

void plan_cube(const config::ClusterConfig& c, const Eyes& eyes, const protocol::ViewSpec& base, ViewPlan& plan) {
    for (CubeFace face : all_cube_faces) {
        if (c.views.layout == Layout::cubemap5 && face == CubeFace::back) continue;
        const bool half = c.views.layout == Layout::cubemap1_4_4 && face != CubeFace::front;
        if (c.views.layout == Layout::cubemap1_4_4 && face == CubeFace::back) continue;
        const ViewMatrices m = cube_face_view(face, eyes.middle, c.views.near_m, c.views.far_m);
        PlannedView v{base, -1, face};
        v.spec.view_id = static_cast<std::uint16_t>(face);
        v.spec.width = v.spec.height = scaled(c.views.face_size, half ? 0.5 : 1.0);
        v.spec.view = m.view;
        v.spec.projection = configured_projection(c.views, m.projection);
        plan.views.push_back(v);
    }
}

void plan_single(const config::ClusterConfig& c, const Eyes& eyes, const protocol::ViewSpec& base, ViewPlan& plan) {
    PlannedView v{base, -1, std::nullopt};
    v.spec.view_id = 0;
    v.spec.width = scaled(c.views.single_size[0], 1.0);
    v.spec.height = scaled(c.views.single_size[1], 1.0);
    v.spec.view = look_at(eyes.middle, eyes.middle - eyes.head_z, eyes.head_y);
    v.spec.projection = configured_projection(
        c.views, perspective(c.views.single_fov_y_deg, double(v.spec.width) / v.spec.height, c.views.near_m, c.views.far_m));
    plan.views.push_back(v);
}

}  // namespace

std::vector<protocol::Eye> eyes_of_screen(config::Eye eye) {
    switch (eye) {
        case config::Eye::mono: return {protocol::Eye::middle};
        case config::Eye::left: return {protocol::Eye::left};
        case config::Eye::right: return {protocol::Eye::right};
        case config::Eye::stereo: return {protocol::Eye::left, protocol::Eye::right};
    }
    return {protocol::Eye::middle};
}

std::array<int, 2> guard_band_pixels(const config::ClusterConfig& c, int width, int height) {
    const double g = c.views.guard_band;
    if (c.views.layout != Layout::screens || c.display.reprojection == config::Reprojection::asis || !(g > 0)) return {0, 0};
    // Capped where the view would pass 16384 pixels: the frustum widens by exactly the pixels the view gets.
    const auto band = [&](int size) { return std::clamp(int(std::lround(g * size)), 0, std::max(0, (16384 - size) / 2)); };
    return {band(width), band(height)};
}

GuardBandCost guard_band_cost(const config::ClusterConfig& c) {
    GuardBandCost cost;
    if (c.views.layout != Layout::screens) return cost;
    for (const config::ScreenConfig& s : c.screens) {
        const auto eyes = std::uint64_t(eyes_of_screen(s.eye).size());
        const int w = scaled(s.size[0], c.views.scale), h = scaled(s.size[1], c.views.scale);
        const auto band = guard_band_pixels(c, w, h);
        const std::uint64_t own = std::uint64_t(w) * std::uint64_t(h);
        cost.screen_pixels += eyes * own;
        cost.extra_pixels += eyes * (std::uint64_t(w + 2 * band[0]) * std::uint64_t(h + 2 * band[1]) - own);
    }
    return cost;
}

std::vector<int> screens_by_view_id(const config::ClusterConfig& c) {
    std::vector<int> screens;
    for (std::size_t i = 0; i < c.screens.size(); ++i)
        for (std::size_t k = 0; k < eyes_of_screen(c.screens[i].eye).size(); ++k) screens.push_back(int(i));
    return screens;
}

Mat4 configured_projection(const config::ViewsConfig& views, const Mat4& gl_projection) {
    return with_depth_mapping(gl_projection, views.depth_convention == config::DepthConvention::reversed,
                              views.depth_range == config::DepthRange::zero_to_one);
}

ViewPlan plan_views(const config::ClusterConfig& c, const HeadPose& pose, const Mat4& navigation) {
    const Eyes eyes = eyes_of(pose, c.tracking.eye_offset_m, c.display.eye_separation_m);
    const protocol::ViewSpec base = base_spec(c, pose, navigation);
    ViewPlan plan;
    switch (c.views.layout) {
        case Layout::screens: plan_screens(c, eyes, base, plan); break;
        case Layout::cubemap6:
        case Layout::cubemap5:
        case Layout::cubemap1_4_4: plan_cube(c, eyes, base, plan); break;
        case Layout::single: plan_single(c, eyes, base, plan); break;
    }
    return plan;
}

}  // namespace hrr::views
