// Screen and cube-face projections against hand-computed cases, and the
// property that defines them: a screen's corners land on the corners of NDC.
#include <gtest/gtest.h>

#include <random>

#include "common/math/camera.hpp"
#include "common/math/cube_faces.hpp"
#include "common/math/off_axis.hpp"

using namespace hrr::math;

namespace {

// NDC x, y, z of a room point.
Vec3 ndc(const ViewMatrices& m, const Vec3& p) {
    const Vec4 clip = transform(multiply(m.projection, m.view), {p[0], p[1], p[2], 1});
    return {clip[0] / clip[3], clip[1] / clip[3], clip[2] / clip[3]};
}

// A 3 m cube CAVE around the origin, floor at y = 0.
const ScreenRect front{{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {-1.5, 3, -1.5}};
const ScreenRect left_wall{{-1.5, 0, 1.5}, {-1.5, 0, -1.5}, {-1.5, 3, 1.5}};
const ScreenRect floor_screen{{-1.5, 0, 1.5}, {1.5, 0, 1.5}, {-1.5, 0, -1.5}};

}  // namespace

TEST(OffAxis, ACentredEyeSeesASymmetricFrustum) {
    const ScreenRect square{{-1, -1, -1}, {1, -1, -1}, {-1, 1, -1}};
    const auto m = off_axis_view(square, {0, 0, 0}, 0.1, 100);
    ASSERT_TRUE(m);
    const Mat4 expected = perspective(90, 1, 0.1, 100);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(m->projection[std::size_t(i)], expected[std::size_t(i)], 1e-12) << i;
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(m->view[std::size_t(i)], identity()[std::size_t(i)], 1e-15) << i;
}

TEST(OffAxis, AnEyeOffCentreShiftsTheFrustum) {
    const ScreenRect square{{-1, -1, -1}, {1, -1, -1}, {-1, 1, -1}};
    const auto m = off_axis_view(square, {0.5, 0, 0}, 0.1, 100);
    ASSERT_TRUE(m);
    // l = (−1 − 0.5)·0.1, r = (1 − 0.5)·0.1: (r + l) / (r − l) = −0.5; 2n / (r − l) = 1.
    EXPECT_NEAR(at(m->projection, 0, 2), -0.5, 1e-12);
    EXPECT_NEAR(at(m->projection, 0, 0), 1.0, 1e-12);
    EXPECT_NEAR(at(m->projection, 1, 2), 0.0, 1e-12);
    EXPECT_NEAR(at(m->view, 0, 3), -0.5, 1e-15) << "view = R·T(−eye), R the identity for this screen";
}

TEST(OffAxis, FloorAndSideWallsFaceTheViewer) {
    const Vec3 head{0.2, 1.7, -0.3};
    const auto floor_view = off_axis_view(floor_screen, head, 0.05, 1000);
    ASSERT_TRUE(floor_view);
    EXPECT_NEAR(floor_screen.normal()[1], 1.0, 1e-15) << "the floor's normal points up, at the viewer";
    const Vec4 below = transform(floor_view->view, {0.2, 0, -0.3, 1});  // the point under the head
    EXPECT_NEAR(below[0], 0, 1e-12);
    EXPECT_NEAR(below[1], 0, 1e-12);
    EXPECT_NEAR(below[2], -1.7, 1e-12) << "1.7 m in front of the eye";
    EXPECT_NEAR(left_wall.normal()[0], 1.0, 1e-15) << "the left wall's normal points right, into the CAVE";
    ASSERT_TRUE(off_axis_view(left_wall, head, 0.05, 1000));
}

TEST(OffAxis, EveryScreensCornersLandOnTheCornersOfNdcFromAnyEye) {
    std::mt19937 random(7);
    std::uniform_real_distribution<double> inside(-1.4, 1.4), height(0.1, 2.9);
    for (const ScreenRect* s : {&front, &left_wall, &floor_screen})
        for (int trial = 0; trial < 200; ++trial) {
            const Vec3 eye{inside(random), height(random), inside(random)};
            const auto m = off_axis_view(*s, eye, 0.05, 1000);
            ASSERT_TRUE(m);
            const Vec3 bl = ndc(*m, s->bottom_left), br = ndc(*m, s->bottom_right), tl = ndc(*m, s->top_left), tr = ndc(*m, s->top_right());
            for (auto [p, x, y] : {std::tuple{bl, -1.0, -1.0}, {br, 1.0, -1.0}, {tl, -1.0, 1.0}, {tr, 1.0, 1.0}}) {
                EXPECT_NEAR(p[0], x, 1e-9);
                EXPECT_NEAR(p[1], y, 1e-9);
            }
        }
}

TEST(OffAxis, AnEyeBehindOrOnTheScreenHasNoFrustum) {
    EXPECT_FALSE(off_axis_view(front, {0, 1.5, -2.0}, 0.05, 1000));
    EXPECT_FALSE(off_axis_view(front, {0, 1.5, -1.5}, 0.05, 1000));
    EXPECT_FALSE(off_axis_view(ScreenRect{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {0, 0, 1}, 0.05, 1000)) << "degenerate rectangle";
}

TEST(CubeFaces, EachFaceLooksAlongItsAxisWithItsUp) {
    const Vec3 centre{0.1, 1.6, 0.2};
    for (CubeFace face : all_cube_faces) {
        const ViewMatrices m = cube_face_view(face, centre, 0.05, 1000);
        const FaceAxes axes = face_axes(face);
        const Vec3 ahead = ndc(m, centre + 5.0 * axes.look);
        EXPECT_NEAR(ahead[0], 0, 1e-12) << to_string(face);
        EXPECT_NEAR(ahead[1], 0, 1e-12) << to_string(face);
        // 90°: one unit ahead and one unit up is the top edge.
        const Vec3 edge = ndc(m, centre + axes.look + axes.up);
        EXPECT_NEAR(edge[0], 0, 1e-12) << to_string(face);
        EXPECT_NEAR(edge[1], 1, 1e-12) << to_string(face);
    }
    EXPECT_EQ(face_axes(CubeFace::top).up, (Vec3{0, 0, 1}));
    EXPECT_EQ(face_axes(CubeFace::bottom).up, (Vec3{0, 0, -1}));
}

TEST(DepthMapping, NearAndFarLandWhereEachConventionAndRangeSays) {
    const double n = 0.1, f = 100;
    const Mat4 gl = perspective(60, 1, n, f);
    auto window_depth = [&](const Mat4& p, double distance, bool zero_to_one) {
        const Vec4 clip = transform(p, {0, 0, -distance, 1});
        const double z = clip[2] / clip[3];
        return zero_to_one ? z : 0.5 * z + 0.5;
    };
    for (bool reversed : {false, true})
        for (bool zero_to_one : {false, true}) {
            const Mat4 p = with_depth_mapping(gl, reversed, zero_to_one);
            EXPECT_NEAR(window_depth(p, n, zero_to_one), reversed ? 1.0 : 0.0, 1e-12) << reversed << zero_to_one;
            EXPECT_NEAR(window_depth(p, f, zero_to_one), reversed ? 0.0 : 1.0, 1e-12) << reversed << zero_to_one;
        }
}
