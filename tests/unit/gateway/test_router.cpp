// Which nodes get which tile: the views' own screens in the screens layout,
// and per tile, from the head's position, in the cube layouts.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/config/config_loader.hpp"
#include "tests/support/cave_config.hpp"
#include "gateway/router.hpp"
#include "views/view_planner.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace hrr::views;
using namespace hrr::math;
using nlohmann::json;

namespace {

config::ClusterConfig cave(const char* layout, Vec3 head = {0, 1.7, 0}) {
    json j = test::cave_json();
    j["views"] = {{"layout", layout}, {"face_size", 1024}};
    j["tracking"] = {{"head", head}};
    return test::valid_config(j);
}

struct Frame {
    std::vector<protocol::FrameView> views;
    Vec3 head;
};

Frame frame_of(const config::ClusterConfig& c) {
    const HeadPose pose = static_head(c.tracking);
    Frame f;
    for (const PlannedView& v : plan_views(c, pose).views) f.views.push_back({v.spec, {0, 0, 0, 0}, 4, 4});
    f.head = eyes_of(pose, c.tracking.eye_offset_m, c.display.eye_separation_m).middle;
    return f;
}

using Nodes = std::vector<int>;

}  // namespace

TEST(Router, ScreensLayoutSendsAViewOnlyToItsScreensNode) {
    const auto c = cave("screens");
    const auto f = frame_of(c);
    Router router(c, f.views, f.head);
    EXPECT_EQ(router.nodes_for(0, 0, 0, 256, 256), Nodes{1});
    EXPECT_EQ(router.nodes_for(1, 512, 512, 256, 256), Nodes{2});
    EXPECT_EQ(router.nodes_for(2, 0, 0, 256, 256), Nodes{3}) << "the stereo screen's left eye";
    EXPECT_EQ(router.nodes_for(3, 0, 0, 256, 256), Nodes{3}) << "and its right eye";
    EXPECT_EQ(router.nodes_for(4, 0, 0, 256, 256), Nodes{4});
    EXPECT_TRUE(router.nodes_for(9, 0, 0, 256, 256).empty()) << "a view the frame does not have";
    EXPECT_EQ(router.all_nodes(), (Nodes{1, 2, 3, 4}));
}

TEST(Router, FromTheCentreEachFacesMiddleGoesToTheScreenAhead) {
    const auto c = cave("cubemap6");
    const auto f = frame_of(c);
    Router router(c, f.views, f.head);
    const int mid = 384, tile = 256;  // the central tile of a 1024² face
    EXPECT_EQ(router.nodes_for(std::uint16_t(CubeFace::front), mid, mid, tile, tile), Nodes{1});
    EXPECT_EQ(router.nodes_for(std::uint16_t(CubeFace::left), mid, mid, tile, tile), Nodes{2});
    EXPECT_EQ(router.nodes_for(std::uint16_t(CubeFace::right), mid, mid, tile, tile), Nodes{3});
    EXPECT_EQ(router.nodes_for(std::uint16_t(CubeFace::bottom), mid, mid, tile, tile), Nodes{4});
    EXPECT_TRUE(router.nodes_for(std::uint16_t(CubeFace::top), mid, mid, tile, tile).empty()) << "no screen shows the sky straight up";
    EXPECT_TRUE(router.nodes_for(std::uint16_t(CubeFace::back), mid, mid, tile, tile).empty()) << "no screen behind the viewer at eye height";
}

TEST(Router, AFacesEdgeTileGoesToBothScreensAtThatEdge) {
    const auto c = cave("cubemap6");
    const auto f = frame_of(c);
    Router router(c, f.views, f.head);
    // The front face's bottom-left corner tile looks down-left: front wall, left wall and floor meet there.
    const Nodes corner = router.nodes_for(std::uint16_t(CubeFace::front), 0, 768, 256, 256);
    for (int node : {1, 2, 4}) EXPECT_TRUE(std::count(corner.begin(), corner.end(), node)) << "node " << node;
    EXPECT_FALSE(std::count(corner.begin(), corner.end(), 3)) << "not the right wall";
    // The back face's bottom row is the floor behind the viewer.
    const Nodes behind = router.nodes_for(std::uint16_t(CubeFace::back), 384, 768, 256, 256);
    EXPECT_TRUE(std::count(behind.begin(), behind.end(), 4));
    EXPECT_FALSE(std::count(behind.begin(), behind.end(), 1));
}

TEST(Router, AnEyeNearAWallStillRoutesThatWallsFace) {
    const auto c = cave("cubemap5", {-1.3, 1.7, 0});
    const auto f = frame_of(c);
    Router router(c, f.views, f.head);
    const Nodes left = router.nodes_for(std::uint16_t(CubeFace::left), 384, 384, 256, 256);
    EXPECT_TRUE(std::count(left.begin(), left.end(), 2));
    // Across the CAVE the right face reaches the right wall (and, for content near the head, the front
    // wall and floor from an eye that moved); never the left wall behind it.
    const Nodes right = router.nodes_for(std::uint16_t(CubeFace::right), 384, 384, 256, 256);
    EXPECT_TRUE(std::count(right.begin(), right.end(), 3));
    EXPECT_FALSE(std::count(right.begin(), right.end(), 2));
}

TEST(Router, TheMarginAdmitsWhatAMovedEyeCouldSee) {
    const ScreenRect front{{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {-1.5, 3, -1.5}};
    // A small box far out to the left, just outside the front wall's view from the eye.
    const Vec3 eye{0, 1.5, 0};
    std::vector<Vec3> box;
    for (double dx : {0.0, 0.1})
        for (double dy : {0.0, 0.1})
            for (double dz : {0.0, 0.1}) box.push_back({-3.3 + dx, 1.5 + dy, -3.0 + dz});
    EXPECT_FALSE(may_be_seen(front, eye, 0.0, 0.05, box)) << "outside the frustum through the left edge";
    EXPECT_TRUE(may_be_seen(front, eye, 0.5, 0.05, box)) << "an eye 0.5 m to the right sees it through the wall";
    std::vector<Vec3> behind;
    for (const Vec3& p : box) behind.push_back({p[0] + 3.3, p[1], -p[2]});
    EXPECT_FALSE(may_be_seen(front, eye, 0.3, 0.05, behind)) << "behind the viewer";
    std::vector<Vec3> ahead;
    for (const Vec3& p : box) ahead.push_back({p[0] + 3.3, p[1], p[2]});
    EXPECT_TRUE(may_be_seen(front, eye, 0.0, 0.05, ahead));
}
