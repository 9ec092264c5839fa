// The nodes' local layer: local content drawn at the depth the geometry says,
// composited with the remote's reprojected image so that the nearer wins either
// way; triangles across the near plane clipped, those behind the viewer left
// out; a mesh that does not load is left out with
// its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "displaynode/reproject/local_layer.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "tests/support/test_views.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/reprojection_target.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using namespace hrr::protocol;

namespace {

constexpr Rgba8 background{1, 2, 3, 255};

struct Target : test::TargetImages {
    explicit Target(const ViewSpec& spec) : TargetImages(spec, background) {}
};

// A square facing the eye at the origin, `z` metres ahead, `half` metres from its centre to its sides.
LocalLayer::Part square(double z, double half, Rgba8 color, double x = 0) {
    return {{{x - half, -half, -z}, {x + half, -half, -z}, {x + half, half, -z}, {x - half, half, -z}}, {{0, 1, 2}, {0, 2, 3}}, color};
}

// A remote view of a wall `z` metres ahead filling the whole view.
DecodedView remote_wall(const ViewSpec& spec, double z) {
    DecodedView v;
    v.view.spec = spec;
    v.color = Image<Rgba8>(spec.width, spec.height, Rgba8{0, 200, 0, 255});
    v.depth = Image<float>(spec.width, spec.height, test::depth_at(spec, z));
    return v;
}

}  // namespace

TEST(LocalLayer, ASquareLandsAtTheDepthItsGeometrySaysLitFromTheEye) {
    ThreadPool pool(2);
    for (bool reversed : {false, true}) {
        const ViewSpec spec = test::camera(64, {0, 0, 0}, reversed);
        Target target(spec);
        LocalLayer layer({square(2.0, 0.5, Rgba8{200, 100, 50, 255})}, false);
        layer.draw(target.t, pool);
        // Half a metre at 2 m in a 60° view: tan⁻¹(0.25)/tan(30°) of the half-width, 13.9 of 32 pixels.
        const double half_px = 0.25 / std::tan(M_PI / 6) * 32;
        EXPECT_FLOAT_EQ(target.depth.at(32, 32), test::depth_at(spec, 2.0)) << "reversed " << reversed;
        EXPECT_GE(target.color.at(32, 32).r, 190) << "facing the eye: (nearly) fully lit";
        EXPECT_EQ(target.color.at(32, 32).b, 49 + (target.color.at(32, 32).r - 199) / 4) << "its own colour, lit";
        EXPECT_EQ(target.color.at(int(32 + half_px + 1.5), 32), background) << "nothing beside it";
        EXPECT_NE(target.color.at(int(32 + half_px - 1.5), 32), background);
        EXPECT_NE(target.color.at(32, int(32 - half_px + 1.5)), background) << "in the upper band of rows too";
        EXPECT_EQ(target.color.at(2, 2), background);
    }
}

TEST(LocalLayer, TheNearerOfRemoteAndLocalWinsEitherWay) {
    ThreadPool pool(2);
    const ViewSpec spec = test::camera(64, {0, 0, 0}, true);
    const Rgba8 local{200, 100, 50, 255};
    for (const auto& [remote_z, local_wins] : {std::pair{3.0, true}, std::pair{1.5, false}}) {
        Target target(spec);
        Reprojector reprojector(pool);
        ASSERT_TRUE(reprojector.reproject(remote_wall(spec, remote_z), target.t, Splat::point));
        LocalLayer({square(2.0, 0.5, local)}).draw(target.t, pool);
        EXPECT_EQ(target.color.at(32, 32).g != 200, local_wins) << "remote wall at " << remote_z << " m, local square at 2 m";
        EXPECT_EQ(target.color.at(2, 2), (Rgba8{0, 200, 0, 255})) << "the remote around it";
    }
}

TEST(LocalLayer, TrianglesAcrossTheNearPlaneAreClippedAndThoseBehindAreLeftOut) {
    ThreadPool pool(1);
    const ViewSpec spec = test::camera(64, {0, 0, 0}, true, 0.1, 100.0);
    // A floor from 1 m behind the eye to 5 m ahead, 0.5 m below it: it crosses the near plane.
    LocalLayer::Part floor{{{-1, -0.5, 1}, {1, -0.5, 1}, {1, -0.5, -5}, {-1, -0.5, -5}}, {{0, 1, 2}, {0, 2, 3}}, Rgba8{90, 90, 90, 255}};
    LocalLayer::Part behind = square(-2.0, 0.5, Rgba8{255, 0, 0, 255});  // 2 m behind the eye
    Target target(spec);
    LocalLayer({floor, behind}).draw(target.t, pool);
    std::size_t drawn = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float d = target.depth.at(x, y);
            ASSERT_TRUE(std::isfinite(d) && d >= 0 && d <= 1) << x << "," << y << ": " << d;
            ASSERT_NE(target.color.at(x, y), (Rgba8{255, 0, 0, 255})) << "what is behind the viewer is not drawn";
            drawn += target.color.at(x, y) != background;
        }
    EXPECT_GT(drawn, 64u * 10u) << "the floor's part ahead of the eye is there";
    EXPECT_EQ(target.color.at(32, 2), background) << "above the horizon: no floor";
    EXPECT_NE(target.color.at(32, 62), background) << "below it, near the eye: the floor, clipped at the near plane";
}

TEST(LocalLayer, TheWandsRayIsDrawnWhileItIsTrackedInFrontOfTheRemote) {
    ThreadPool pool(1);
    const ViewSpec spec = test::camera(256, {0, 0, 0}, true);
    const math::Mat4 wand = math::translation(0.1, -0.1, -0.3);  // before the eye, pointing along -z, away from it
    const LocalLayer layer({}, true);
    EXPECT_TRUE(layer.empty()) << "no tracked wand: nothing to draw";
    EXPECT_FALSE(layer.empty(wand));
    EXPECT_TRUE(LocalLayer({}, false).empty(wand)) << "display.wand_ray false";
    Target target(spec);
    const DecodedView wall = remote_wall(spec, 1.0);  // the remote's surface 1 m ahead, across the ray's path
    Reprojector reprojector(pool);
    ASSERT_TRUE(reprojector.reproject(wall, target.t, Splat::point));
    LocalLayer(layer).draw(target.t, pool);  // untracked: the remote alone
    std::size_t ray = 0;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) ray += target.color.at(x, y).r > 60;
    EXPECT_EQ(ray, 0u);
    LocalLayer(layer).draw(target.t, pool, wand);
    std::size_t before_wall = 0, behind_wall = 0;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x)
            if (target.color.at(x, y).r > 60) {
                const bool near_half = x > 145;  // the tip's end, at 0.3 m, lies right of the centre; the wall is crossed at x 150
                (near_half ? before_wall : behind_wall) += 1;
            }
    EXPECT_GT(before_wall, 50u) << "the beam where it is nearer than the wall";
    EXPECT_EQ(behind_wall, 0u) << "beyond 1 m the wall hides it: depth-composited like all local content";
}

TEST(LocalLayer, AMeshThatDoesNotLoadIsLeftOutWithItsReason) {
    const test::TempDir temp("hrr-local");
    const auto& dir = temp.path();
    std::ofstream(dir / "good.obj") << "v 0 0 -2\nv 1 0 -2\nv 0 1 -2\nf 1 2 3\n";
    std::ofstream(dir / "bad.obj") << "v 0 0\nf 1 2 3\n";
    config::ClusterConfig c;
    c.local_content = {{(dir / "good.obj").string(), math::identity(), math::Vec3{1, 0, 0}}, {(dir / "bad.obj").string(), math::identity(), {}}};
    std::vector<std::string> errors;
    const LocalLayer layer = LocalLayer::from_config(c, &errors);
    EXPECT_EQ(layer.triangle_count(), 1u) << "the good one is kept";
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_NE(errors[0].find("bad.obj"), std::string::npos) << errors[0];
    EXPECT_NE(errors[0].find(":1: vertex needs three numbers"), std::string::npos) << errors[0];
}
