// The node's own cut (cut_away.hpp): with the remote's clipping plane in the room, the reprojected
// pixels whose surface lies on the removed side become background at the far depth, in every depth
// convention, and nothing else changes.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "displaynode/reproject/cut_away.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "views/depth_convention.hpp"

using namespace hrr;
using namespace hrr::displaynode;

TEST(CutAway, PixelsOnTheRemovedSideBecomeBackground) {
    for (const bool reversed : {false, true}) {
        protocol::ViewSpec spec;
        spec.width = 64;
        spec.height = 32;
        spec.depth_convention = reversed ? protocol::DepthConvention::reversed : protocol::DepthConvention::standard;
        spec.depth_range = reversed ? protocol::DepthRange::zero_to_one : protocol::DepthRange::minus_one_to_one;
        spec.projection = math::with_depth_mapping(math::perspective(90, 2, 0.1, 100), reversed, reversed);
        spec.view = math::translation(0, 0, 0);  // the eye at the room's origin, looking along -z
        Image<Rgba8> color(64, 32, Rgba8{200, 100, 50, 255});
        Image<float> depth(64, 32);
        // A wall at z = -2 everywhere; its window depth from the projection.
        const math::Vec4 clip = math::transform(spec.projection, {0, 0, -2, 1});
        const float wall = float(views::window_depth(spec.depth_range, clip[2] / clip[3]));
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 64; ++x) depth.at(x, y) = wall;
        const float far = protocol::codec::far_depth(spec.depth_convention);
        depth.at(0, 0) = far;  // a background pixel stays as it is
        ReprojectionTarget target{color.view(), depth.view(), spec};
        // Removes x > 0.5 m: the wall at z = -2 spans x in [-4, 4] (90° across 2:1), so the right 7/16.
        const Rgba8 background{0, 0, 255, 255};
        EXPECT_EQ(hide_cut_away(target, {0, 0, 0, 0}, background), 0u) << "no plane, nothing hidden";
        const std::uint64_t hidden = hide_cut_away(target, {1, 0, 0, -0.5}, background);
        EXPECT_EQ(hidden, 28u * 32) << (reversed ? "reversed" : "standard");
        for (int y = 0; y < 32; ++y)
            for (int x = 1; x < 64; ++x) {
                const bool removed = (x + 0.5) / 64 * 8 - 4 > 0.5;
                ASSERT_EQ(color.at(x, y) == background, removed) << x << "," << y;
                ASSERT_EQ(depth.at(x, y) == far, removed);
            }
    }
}
