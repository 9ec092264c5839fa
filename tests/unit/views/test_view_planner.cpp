// Views planned from the pose and the layout: which views, their ids, sizes
// and matrices, for every layout of CONFIG.md §3.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/config/config_loader.hpp"
#include "tests/support/cave_config.hpp"
#include "common/math/camera.hpp"
#include "views/view_planner.hpp"

using namespace hrr;
using namespace hrr::views;
using nlohmann::json;

namespace {

config::ClusterConfig cave(const char* layout, const char* extra = "{}") {
    json j = test::cave_json();
    j["views"] = {{"layout", layout}, {"face_size", 1024}, {"scale", 0.5}};
    j.merge_patch(json::parse(extra));
    return test::valid_config(j);
}

math::Vec3 ndc_of(const protocol::ViewSpec& v, const math::Vec3& p) {
    const auto clip = math::transform(math::multiply(v.projection, math::multiply(v.view, v.model)), {p[0], p[1], p[2], 1});
    return {clip[0] / clip[3], clip[1] / clip[3], clip[2] / clip[3]};
}

}  // namespace

TEST(ViewPlanner, ScreensLayoutHasOneViewPerScreenAndEye) {
    const auto c = cave("screens");
    const auto plan = plan_views(c, static_head(c.tracking));
    ASSERT_EQ(plan.views.size(), 5u) << "four screens, the stereo one twice";
    for (std::size_t i = 0; i < plan.views.size(); ++i) EXPECT_EQ(plan.views[i].spec.view_id, i);
    EXPECT_EQ(plan.views[2].screen, 2);
    EXPECT_EQ(plan.views[2].spec.eye, protocol::Eye::left);
    EXPECT_EQ(plan.views[3].screen, 2);
    EXPECT_EQ(plan.views[3].spec.eye, protocol::Eye::right);
    EXPECT_EQ(plan.views[0].spec.eye, protocol::Eye::middle);
    EXPECT_EQ(plan.views[0].spec.width, 880) << "views.scale 0.5 of 1600, and views.guard_band 0.05 of that on each side";
    EXPECT_EQ(plan.views[0].spec.depth_convention, protocol::DepthConvention::reversed) << "the default";
    EXPECT_EQ(plan.views[0].spec.depth_range, protocol::DepthRange::zero_to_one);
}

TEST(ViewPlanner, AScreensViewMapsItsCornersToNdcCornersAndNearToReversedOne) {
    const auto c = cave("screens", R"({"views": {"guard_band": 0}})");
    const auto plan = plan_views(c, static_head(c.tracking));
    const auto& front = plan.views[0].spec;
    const math::Vec3 tr{1.5, 3, -1.5};
    const auto p = ndc_of(front, tr);
    EXPECT_NEAR(p[0], 1, 1e-9);
    EXPECT_NEAR(p[1], 1, 1e-9);
    // Reversed depth in [0, 1]: a point on the near plane straight ahead has depth 1.
    const auto near_point = ndc_of(front, {0, 1.7, -c.views.near_m});
    EXPECT_NEAR(near_point[2], 1.0, 1e-9);
}

TEST(ViewPlanner, TheGuardBandGrowsAScreensViewByWholePixelsOfItsOwnSizeInItsPlane) {
    const auto c = cave("screens", R"({"views": {"guard_band": 0.1}})");  // the front screen 1600 × 1600 at views.scale 0.5
    const auto banded = plan_views(c, static_head(c.tracking)).views[0].spec;
    EXPECT_EQ(banded.width, 800 + 2 * 80);
    // The screen's own corners land 80 pixels in from the view's edges: the pixels keep their size.
    const auto tr = ndc_of(banded, {1.5, 3, -1.5}), bl = ndc_of(banded, {-1.5, 0, -1.5});
    EXPECT_NEAR(tr[0], 800.0 / 960.0, 1e-9);
    EXPECT_NEAR(tr[1], 800.0 / 960.0, 1e-9);
    EXPECT_NEAR(bl[0], -800.0 / 960.0, 1e-9);
    EXPECT_NEAR(bl[1], -800.0 / 960.0, 1e-9);
    const auto cost = guard_band_cost(c);
    EXPECT_EQ(cost.screen_pixels, 5u * 800 * 800) << "four screens, one of them stereo";
    EXPECT_EQ(cost.extra_pixels, 5u * (960 * 960 - 800 * 800));
    // Near the 16384-pixel limit the band is what fits, and the frustum widens by exactly that.
    const auto wide = cave("screens", R"({"views": {"guard_band": 0.05, "scale": 1}, "screens": [{"name": "front", "node": 1, "size": [16000, 800],
        "bottom_left": [-1.5, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [-1.5, 3, -1.5]}], "nodes": [{"rank": 1}]})");
    const auto wide_view = plan_views(wide, static_head(wide.tracking)).views.at(0).spec;
    EXPECT_EQ(wide_view.width, 16384) << "16000 and 192 a side, not 800";
    EXPECT_NEAR(ndc_of(wide_view, {1.5, 3, -1.5})[0], 16000.0 / 16384.0, 1e-9);
    // Rounded to whole pixels a side: 0.05 of 801 is 40.05 → 40.
    const auto odd = cave("screens", R"({"views": {"guard_band": 0.05, "scale": 0.500625}})");
    EXPECT_EQ(plan_views(odd, static_head(odd.tracking)).views[0].spec.width, 801 + 2 * 40);
    // Cube layouts and `asis` need none.
    EXPECT_EQ(guard_band_cost(cave("cubemap6", R"({"views": {"guard_band": 0.1}})")).extra_pixels, 0u);
    const auto asis = cave("screens", R"({"views": {"guard_band": 0.1}, "display": {"reprojection": "asis"}})");
    EXPECT_EQ(plan_views(asis, static_head(asis.tracking)).views[0].spec.width, 800);
    EXPECT_EQ(guard_band_cost(asis).extra_pixels, 0u);
}

TEST(ViewPlanner, StereoEyesSitHalfTheSeparationEitherSideOfTheHead) {
    const auto c = cave("screens", R"({"tracking": {"head_yaw_deg": 90}, "display": {"eye_separation_m": 0.06}})");
    const Eyes eyes = eyes_of(static_head(c.tracking), c.tracking.eye_offset_m, c.display.eye_separation_m);
    // Turned 90° counter-clockwise about +y, the head's +x points along −z.
    EXPECT_NEAR(eyes.left[2], 0.03, 1e-12);
    EXPECT_NEAR(eyes.right[2], -0.03, 1e-12);
    EXPECT_NEAR(eyes.middle[1], 1.7, 1e-12);
}

TEST(ViewPlanner, CubeLayoutsHaveTheirFacesIdsAndSizes) {
    {
        const auto plan = plan_views(cave("cubemap6"), HeadPose{});
        ASSERT_EQ(plan.views.size(), 6u);
        for (std::size_t i = 0; i < 6; ++i) {
            EXPECT_EQ(plan.views[i].spec.view_id, i);
            EXPECT_EQ(plan.views[i].spec.width, 1024);
        }
    }
    {
        const auto plan = plan_views(cave("cubemap5"), HeadPose{});
        ASSERT_EQ(plan.views.size(), 5u);
        for (const auto& v : plan.views) EXPECT_NE(v.face, math::CubeFace::back);
        EXPECT_EQ(plan.views[1].spec.view_id, 2) << "ids name faces: left stays 2 without the back face";
    }
    {
        const auto plan = plan_views(cave("cubemap1+4/4"), HeadPose{});
        ASSERT_EQ(plan.views.size(), 5u);
        EXPECT_EQ(plan.views[0].spec.width, 1024) << "the front at full size";
        for (std::size_t i = 1; i < 5; ++i) EXPECT_EQ(plan.views[i].spec.width, 512) << "the sides at half";
    }
}

TEST(ViewPlanner, CubeFacesAreCentredBetweenTheEyes) {
    const auto c = cave("cubemap6", R"({"tracking": {"head": [0.3, 1.6, -0.2]}})");
    const auto plan = plan_views(c, static_head(c.tracking));
    const auto ahead = ndc_of(plan.views[0].spec, {0.3, 1.6, -5});  // straight ahead of the head, on the front face
    EXPECT_NEAR(ahead[0], 0, 1e-12);
    EXPECT_NEAR(ahead[1], 0, 1e-12);
}

TEST(ViewPlanner, SingleLayoutLooksWhereTheHeadLooks) {
    config::ClusterConfig desktop = cave("screens");
    desktop.screens[2].eye = config::Eye::mono;
    desktop.views.layout = config::Layout::single;
    desktop.tracking.head_yaw_deg = 90;  // looking along −x
    const auto plan = plan_views(desktop, static_head(desktop.tracking));
    ASSERT_EQ(plan.views.size(), 1u);
    EXPECT_EQ(plan.views[0].spec.width, 1280);
    const auto ahead = ndc_of(plan.views[0].spec, {-4, 1.7, 0});
    EXPECT_NEAR(ahead[0], 0, 1e-12);
    EXPECT_NEAR(ahead[1], 0, 1e-12);
}

TEST(ViewPlanner, AScreenTheEyeIsBehindIsLeftOutAndSaidSo) {
    auto c = cave("screens");
    c.tracking.head = {0, 1.7, -2.0};  // behind the front wall
    const auto plan = plan_views(c, static_head(c.tracking));
    ASSERT_EQ(plan.screens_not_visible, std::vector<int>{0});
    for (const auto& v : plan.views) EXPECT_NE(v.screen, 0);
    EXPECT_EQ(plan.views.front().spec.view_id, 1) << "the others keep their ids";
}
