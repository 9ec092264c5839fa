#pragma once
// Tracked pose + screen layout → the views to request (CONFIG.md §2–§3,
// `views.layout`). Pure: the same pose and config always give the same views,
// ids and sizes, so the router and the nodes can rely on them.
//
// view_ids: `screens` numbers (screen, eye) pairs in config order, left before
// right for a stereo screen; cube layouts use the face's index (front 0, back
// 1, left 2, right 3, top 4, bottom 5; cubemap5 has no 1), so an id names the
// same face in every layout; `single` is view 0.

#include <optional>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "common/math/cube_faces.hpp"
#include "views/head_pose.hpp"
#include "protocol/messages.hpp"

namespace hrr::views {

struct PlannedView {
    protocol::ViewSpec spec;
    int screen = -1;                          // index into config.screens (`screens` layout)
    std::optional<math::CubeFace> face;       // cube layouts
};

struct ViewPlan {
    std::vector<PlannedView> views;
    // Screens an eye could not see this time (the eye on or behind its plane): their views are left out.
    std::vector<int> screens_not_visible;
};

// `navigation`: CONFIG.md §4a's N; every view's model is N · scene.to_room.
ViewPlan plan_views(const config::ClusterConfig& config, const HeadPose& pose, const math::Mat4& navigation = math::identity());

// The eyes a screen is rendered for, in view-id order (left before right).
std::vector<protocol::Eye> eyes_of_screen(config::Eye eye);
// views.guard_band (CONFIG.md §3) in whole pixels a side, left/right and top/bottom, for a `screens` view of
// width × height (after views.scale): round(g · width), round(g · height), each capped so that the view stays
// within 16384 pixels; none for cube layouts, and none
// with display.reprojection `asis`, which shows the remote's image as it is and never for a moved head.
std::array<int, 2> guard_band_pixels(const config::ClusterConfig& config, int width, int height);
// What views.guard_band costs a request of every `screens` view: the screens' own pixels (after
// views.scale) and those of the bands around them (0 for cube layouts and `asis`).
struct GuardBandCost {
    std::uint64_t screen_pixels = 0, extra_pixels = 0;
};
GuardBandCost guard_band_cost(const config::ClusterConfig& config);
// `screens` layout: the screen (index into config.screens) of each view_id.
std::vector<int> screens_by_view_id(const config::ClusterConfig& config);

// The projection of OpenGL's frustum mapped to the configured depth convention and range.
math::Mat4 configured_projection(const config::ViewsConfig& views, const math::Mat4& gl_projection);

}  // namespace hrr::views
