// Reprojection of a 2.5D view: for its own pose it is the image itself; a
// moved eye moves the points as the geometry says; background never moves;
// adaptive splats close what single points leave open when the surface comes
// nearer; a mesh closes it at any magnification, and mesh-holes leaves what the
// source did not see open where mesh stretches over it; reversed depth at a far/near ratio of 1e6 keeps positions where
// standard depth does not; singular matrices are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/math/camera.hpp"
#include "displaynode/reproject/reprojection.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "tests/support/cave_config.hpp"
#include "tests/support/test_views.hpp"
#include "views/view_planner.hpp"
#include "tests/support/reprojection_target.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using namespace hrr::protocol;

namespace {

using test::camera;
using test::depth_at;

// A wall facing the camera at distance `z` over the middle half of the view, background around it,
// each pixel's colour its own coordinates.
DecodedView wall(const ViewSpec& spec, double z) {
    DecodedView v;
    v.view.spec = spec;
    const int n = spec.width;
    v.color = Image<Rgba8>(n, n, Rgba8{0, 0, 0, 255});
    v.depth = Image<float>(n, n, codec::far_depth(spec.depth_convention));
    const float d = depth_at(spec, z);
    for (int y = n / 4; y < 3 * n / 4; ++y)
        for (int x = n / 4; x < 3 * n / 4; ++x) {
            v.color.at(x, y) = Rgba8{std::uint8_t(x), std::uint8_t(y), 200, 255};
            v.depth.at(x, y) = d;
        }
    return v;
}

struct Target : test::TargetImages {
    explicit Target(const ViewSpec& spec) : TargetImages(spec, Rgba8{1, 2, 3, 255}) {}
};

}  // namespace

constexpr Splat every_splat[] = {Splat::point, Splat::adaptive, Splat::mesh, Splat::mesh_holes};

TEST(Reprojection, ForItsOwnPoseItIsTheImageItself) {
    ThreadPool pool(2);
    for (const Splat splat : every_splat)
    for (bool reversed : {false, true}) {
        const ViewSpec spec = camera(64, {0, 0, 0}, reversed);
        const DecodedView v = wall(spec, 2.0);
        Target target(spec);
        ReprojectionStats stats;
        ASSERT_TRUE(Reprojector(pool).reproject(v, target.t, splat, &stats));
        EXPECT_EQ(stats.points, 32u * 32u);
        EXPECT_EQ(stats.drawn, stats.points);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const bool inside = x >= 16 && x < 48 && y >= 16 && y < 48;
                ASSERT_EQ(target.color.at(x, y), inside ? v.color.at(x, y) : (Rgba8{1, 2, 3, 255}))
                    << x << "," << y << " reversed " << reversed << " splat " << int(splat);
            }
    }
}

TEST(Reprojection, NoRowIsLostWhateverTheSizeAndTheThreads) {
    // Bands of target rows that do not divide the height, and more threads than rows.
    for (const Splat splat : {Splat::point, Splat::mesh})
    for (const auto& [size, threads] : {std::pair{50, 3}, std::pair{17, 7}, std::pair{4, 5}}) {
        ThreadPool pool(static_cast<unsigned>(threads));
        const ViewSpec spec = camera(size, {0, 0, 0}, true);
        const DecodedView v = wall(spec, 2.0);
        Target target(spec);
        ReprojectionStats stats;
        ASSERT_TRUE(Reprojector(pool).reproject(v, target.t, splat, &stats));
        std::size_t drawn = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) drawn += target.color.at(x, y) != Rgba8{1, 2, 3, 255};
        EXPECT_EQ(drawn, stats.points) << size << "² on " << threads << " threads, splat " << int(splat);
        EXPECT_GT(stats.points, 0u);
    }
}

// Each thread splats the points that land in its own band of rows at once and leaves the others to their
// band's thread: a pitched, lowered eye sends many points across bands, and whatever the number of threads
// (one: a single band, nothing left over) the image is the same, pixel for pixel. The surface's depth
// differs at every pixel, so no two points tie and the order of drawing cannot matter.
TEST(Reprojection, PointsThatLandInAnotherThreadsBandAreDrawnAsByOneThread) {
    const ViewSpec spec = camera(96, {0, 0, 0}, true);
    DecodedView v;
    v.view.spec = spec;
    v.color = Image<Rgba8>(96, 96, Rgba8{0, 0, 0, 255});
    v.depth = Image<float>(96, 96, codec::far_depth(spec.depth_convention));
    for (int y = 4; y < 92; ++y)
        for (int x = 4; x < 92; ++x) {
            v.color.at(x, y) = Rgba8{std::uint8_t(x * 2), std::uint8_t(y * 2), std::uint8_t(x + y), 255};
            v.depth.at(x, y) = depth_at(spec, 2.0 + 0.004 * x + 0.0013 * y + (x > 40 && x < 60 ? -0.6 : 0.0));
        }
    ViewSpec pitched = spec;
    pitched.view = math::look_at({0.05, 0.35, -0.4}, {0.05, 0.35 - 0.45, -1.4}, {0, 1, 0});
    for (const Splat splat : every_splat) {
        ThreadPool one(1);
        Target expected(pitched);
        ReprojectionStats expected_stats;
        ASSERT_TRUE(Reprojector(one).reproject(v, expected.t, splat, &expected_stats));
        ASSERT_GT(expected_stats.drawn, 4000u);
        for (const unsigned threads : {2u, 3u, 5u}) {
            ThreadPool pool(threads);
            Target got(pitched);
            ReprojectionStats stats;
            ASSERT_TRUE(Reprojector(pool).reproject(v, got.t, splat, &stats));
            EXPECT_EQ(stats.points, expected_stats.points);
            EXPECT_EQ(stats.drawn, expected_stats.drawn);
            int differ = 0;
            for (int y = 0; y < 96; ++y)
                for (int x = 0; x < 96; ++x)
                    differ += got.color.at(x, y) != expected.color.at(x, y) || got.depth.at(x, y) != expected.depth.at(x, y);
            EXPECT_EQ(differ, 0) << threads << " threads, splat " << int(splat);
        }
    }
}

TEST(Reprojection, ATargetClearedAsItIsDrawnIsTheTargetClearedFirst) {
    // clear_first: points and adaptive clear each row of their band as their points first reach it; the image
    // is the one of clear_target and then the reprojection, over a target full of garbage, for bands with no
    // source rows, points of other bands, a pose that leaves rows untouched, and a refused matrix.
    const Rgba8 background{9, 8, 7, 255};
    const ViewSpec spec = camera(96, {0, 0, 0}, true);
    const DecodedView v = wall(spec, 2.0);
    const DecodedView short_source = wall(camera(4, {0, 0, 0}, true), 2.0);  // 4 rows for 5 bands: some have none
    ViewSpec moved = spec;
    moved.view = math::look_at({0.05, 0.35, -0.4}, {0.05, 0.35 - 0.45, -1.4}, {0, 1, 0});
    ViewSpec singular = spec;
    singular.view = math::Mat4{};
    for (const Splat splat : every_splat)
    for (const unsigned threads : {1u, 3u, 5u})
    for (const auto& [source, target_spec] : {std::pair{&v, spec}, std::pair{&v, moved}, std::pair{&short_source, spec}, std::pair{&v, singular}}) {
        ThreadPool pool(threads);
        Target expected(target_spec), got(target_spec);
        clear_target(expected.t, background);
        const bool drawn = Reprojector(pool).reproject(*source, expected.t, splat);
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) {
                got.color.at(x, y) = Rgba8{std::uint8_t(x), 66, std::uint8_t(y), 1};
                got.depth.at(x, y) = 0.5f;
            }
        EXPECT_EQ(Reprojector(pool).reproject(*source, got.t, splat, nullptr, background), drawn);
        int differ = 0;
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) differ += got.color.at(x, y) != expected.color.at(x, y) || got.depth.at(x, y) != expected.depth.at(x, y);
        EXPECT_EQ(differ, 0) << "splat " << int(splat) << ", " << threads << " threads, source " << source->depth.width() << ", drawn " << drawn;
    }
}

TEST(Reprojection, AMovedEyeMovesTheWallAsTheGeometrySays) {
    ThreadPool pool(2);
    const ViewSpec source = camera(64, {0, 0, 0}, true);
    const DecodedView v = wall(source, 2.0);
    // 0.2 m to the right: a wall 2 m away moves left by 0.2 / (2 tan 30°) of half the view = 5.54 px.
    const ViewSpec moved = camera(64, {0.2, 0, 0}, true);
    const double shift = 0.2 / (2.0 * std::tan(M_PI / 6)) * 32;
    for (const Splat splat : every_splat) {
        Target target(moved);
        ASSERT_TRUE(Reprojector(pool).reproject(v, target.t, splat));
        int leftmost = 64, rightmost = -1;
        for (int x = 0; x < 64; ++x)
            if (target.color.at(x, 32) != Rgba8{1, 2, 3, 255}) leftmost = std::min(leftmost, x), rightmost = std::max(rightmost, x);
        EXPECT_NEAR(leftmost, 16 - shift, 1.0) << "splat " << int(splat);
        EXPECT_NEAR(rightmost, 47 - shift, 1.0) << "splat " << int(splat) << ": nothing smears onto the background";
        EXPECT_EQ(target.color.at(2, 2), (Rgba8{1, 2, 3, 255})) << "the background stays where it is";
    }
}

TEST(Reprojection, AdaptiveSplatsCloseWhatPointsLeaveOpenWhenTheSurfaceComesNearer) {
    ThreadPool pool(2);
    const ViewSpec source = camera(64, {0, 0, 0}, true);
    const DecodedView v = wall(source, 2.0);
    const ViewSpec closer = camera(64, {0, 0, -0.8}, true);  // 1.2 m from the wall: 1.67× larger
    Target points(closer), adaptive(closer);
    ASSERT_TRUE(Reprojector(pool).reproject(v, points.t, Splat::point));
    ASSERT_TRUE(Reprojector(pool).reproject(v, adaptive.t, Splat::adaptive));
    const double open_points = hole_fraction(points.depth.view(), closer.depth_convention);
    const double open_adaptive = hole_fraction(adaptive.depth.view(), closer.depth_convention);
    EXPECT_GT(open_points, 0.05) << "single points leave gaps in a surface that grew";
    EXPECT_EQ(open_adaptive, 0.0) << "adaptive points close them";
}

TEST(Reprojection, AdaptiveSplatsReachTheirNeighboursAndNoFurther) {
    // A surface that comes 1 % nearer is 1 % larger: each point's splat covers its own pixel, and one more
    // only where the next point's pixel is two away. Squares as wide as the gap rounded up (2×2 for every
    // point) would write four pixels a point and show in many pixels a neighbour's colour pushed over them.
    ThreadPool pool(2);
    for (bool reversed : {false, true}) {
        const ViewSpec source = camera(256, {0, 0, 0}, reversed);
        const DecodedView v = wall(source, 2.0);
        // 1.979 m from the wall, not 1.98: no source pixel's centre then lands within rounding of a pixel's edge.
        const ViewSpec nearer = camera(256, {0, 0, -0.021}, reversed);
        Target target(nearer);
        ReprojectionStats stats;
        ASSERT_TRUE(Reprojector(pool).reproject(v, target.t, Splat::adaptive, &stats));
        ASSERT_EQ(stats.drawn, 128u * 128u);
        EXPECT_EQ(hole_fraction(target.depth.view(), nearer.depth_convention), 0.0) << "still closed";
        const double per_point = double(stats.pixels_written) / double(stats.drawn);
        EXPECT_GE(per_point, 1.0);
        EXPECT_LT(per_point, 1.05) << "the wall grew by 1 %: about 2 % more pixels";
        // Every pixel of the wall shows the last source pixel whose centre landed at or before it, in its row
        // and its column (source pixel s lands at (s + ½ − 128)·scale + 128): its own point, or the one before
        // where the 1 % left a pixel between two points. A few may differ where a centre lands within rounding
        // of a pixel's edge, none here.
        const double scale = 2.0 / 1.979;
        auto shows = [&](int t) { return int(std::ceil((t + 1 - 128.0) / scale + 127.5)) - 1; };
        std::size_t off = 0, wall_pixels = 0;
        for (int y = 0; y < 256; ++y)
            for (int x = 0; x < 256; ++x) {
                if (target.depth.at(x, y) == codec::far_depth(nearer.depth_convention)) continue;
                ++wall_pixels;
                const Rgba8 c = target.color.at(x, y);
                off += int(c.r) != shows(x) || int(c.g) != shows(y);
            }
        EXPECT_GT(wall_pixels, 128u * 128u);
        EXPECT_LT(double(off), 0.01 * double(wall_pixels)) << off << " of " << wall_pixels << " reversed " << reversed;
    }
}

TEST(Reprojection, AdaptiveSplatsCloseASurfaceInATargetRolledAgainstItsSource) {
    // A screen rolled against the cube face it shows: the neighbours of a point land left of it, or above.
    ThreadPool pool(2);
    const ViewSpec source = camera(128, {0, 0, 0}, true);
    const DecodedView v = wall(source, 2.0);
    for (const double roll : {3.0, 10.0, 45.0, 90.0, 135.0, 180.0, 270.0}) {
        ViewSpec rolled = camera(128, {0, 0, -0.021}, true);  // 1 % nearer, as above
        const double r = roll * std::acos(-1.0) / 180.0;
        rolled.view = math::look_at({0, 0, -0.021}, {0, 0, -1.021}, {std::sin(r), std::cos(r), 0});
        Target points(rolled), adaptive(rolled);
        ReprojectionStats stats;
        ASSERT_TRUE(Reprojector(pool).reproject(v, points.t, Splat::point));
        ASSERT_TRUE(Reprojector(pool).reproject(v, adaptive.t, Splat::adaptive, &stats));
        ASSERT_EQ(stats.drawn, 64u * 64u) << roll;
        EXPECT_EQ(hole_fraction(adaptive.depth.view(), rolled.depth_convention), 0.0) << "rolled " << roll << "°";
        if (std::fmod(roll, 90.0) != 0.0) {
            EXPECT_GT(hole_fraction(points.depth.view(), rolled.depth_convention), 0.004) << "a turned lattice leaves single points open";
        }
        // About a pixel a point (1.07 at 3°, 1.42 at 45°, 1.00 at 90° and 180°): splats up to their
        // neighbours, not into them, on either side; boxes that took in the neighbours to the left or above
        // wrote 2 at 90° and 4 at 180°.
        EXPECT_LT(double(stats.pixels_written) / double(stats.drawn), 1.6) << "rolled " << roll << "°";
    }
}

TEST(Reprojection, AMeshClosesASurfaceAtAnyMagnificationAndInterpolatesItsColour) {
    ThreadPool pool(2);
    const ViewSpec source = camera(64, {0, 0, 0}, true);
    const DecodedView v = wall(source, 2.0);
    const ViewSpec close = camera(64, {0, 0, -1.4}, true);  // 0.6 m from the wall: 3.3× larger, past adaptive's 3 pixels
    Target adaptive(close), mesh(close);
    ASSERT_TRUE(Reprojector(pool).reproject(v, adaptive.t, Splat::adaptive));
    ASSERT_TRUE(Reprojector(pool).reproject(v, mesh.t, Splat::mesh));
    EXPECT_GT(hole_fraction(adaptive.depth.view(), close.depth_convention), 0.01) << "points of at most 3 pixels leave gaps at 3.3×";
    EXPECT_EQ(hole_fraction(mesh.depth.view(), close.depth_convention), 0.0) << "triangles do not";
    // The wall now covers the whole target: its edge rows and columns too, from corners outside it.
    std::size_t open = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) open += mesh.depth.at(x, y) == codec::far_depth(close.depth_convention);
    EXPECT_EQ(open, 0u) << "triangles reach the target's edges";
    // The wall's colour is its source column in red: across the magnified wall it rises smoothly, never
    // jumping by more than a source pixel's step between neighbours (points would repeat, then jump).
    int rises = 0;
    for (int x = 1; x < 64; ++x) {
        const Rgba8 a = mesh.color.at(x - 1, 32), b = mesh.color.at(x, 32);
        if (a == Rgba8{1, 2, 3, 255} || b == Rgba8{1, 2, 3, 255}) continue;
        EXPECT_GE(b.r, a.r) << x;
        EXPECT_LE(b.r - a.r, 1) << x;
        rises += b.r > a.r;
    }
    EXPECT_GT(rises, 5);
}

// A far wall behind a near square, the eye moved sideways: beside the square the far wall comes into
// view where the source saw only the square. `mesh` stretches triangles over that strip (nothing
// left open), `mesh-holes` leaves it open (the far depth), and both draw the square itself whole.
TEST(Reprojection, MeshHolesLeavesWhatTheSourceDidNotSeeOpenWhereMeshStretches) {
    ThreadPool pool(2);
    const ViewSpec source = camera(64, {0, 0, 0}, true);
    DecodedView v = wall(source, 1.5);  // the square, over the middle half
    const float far_wall = depth_at(source, 4.0);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            if (x < 16 || x >= 48 || y < 16 || y >= 48) {
                v.depth.at(x, y) = far_wall;
                v.color.at(x, y) = Rgba8{0, 255, 0, 255};
            }
    const ViewSpec moved = camera(64, {0.3, 0, 0}, true);
    Target mesh(moved), holes(moved);
    ASSERT_TRUE(Reprojector(pool).reproject(v, mesh.t, Splat::mesh));
    ASSERT_TRUE(Reprojector(pool).reproject(v, holes.t, Splat::mesh_holes));
    const float far = codec::far_depth(moved.depth_convention);
    int open_mesh = 0, open_holes = 0;
    for (int y = 20; y < 44; ++y)
        for (int x = 8; x < 56; ++x) {
            open_mesh += mesh.depth.at(x, y) == far;
            open_holes += holes.depth.at(x, y) == far;
        }
    EXPECT_EQ(open_mesh, 0) << "a rubber sheet over the strip";
    // The strip is the square's shift less the far wall's: 0.3 m seen at 1.5 m and at 4 m, 7.4 − 2.1 ≈ 5 columns.
    EXPECT_GT(open_holes, 24 * 3) << "at least 3 columns of the strip stay open";
    EXPECT_LT(open_holes, 24 * 8) << "and only the strip: the square and the far wall are not cut";
    // The square's middle is the same in both.
    EXPECT_EQ(holes.color.at(28, 32), mesh.color.at(28, 32));
    EXPECT_NE(holes.color.at(28, 32), (Rgba8{0, 255, 0, 255}));
}

// For its own pose a mesh is the image itself even where it has no triangle: a part one pixel thin
// against the background, and the rims of a depth edge that mesh-holes cuts.
TEST(Reprojection, AMeshForItsOwnPoseKeepsThinPartsAndTheRimsOfEdges) {
    ThreadPool pool(2);
    const ViewSpec spec = camera(64, {0, 0, 0}, true);
    DecodedView v = wall(spec, 1.5);
    const float far_wall = depth_at(spec, 4.0);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            if ((x < 16 || x >= 48 || y < 16 || y >= 48) && y >= 8) {  // a far wall below row 8, and above it
                v.depth.at(x, y) = far_wall;
                v.color.at(x, y) = Rgba8{0, 255, std::uint8_t(x), 255};
            }
    for (int x = 2; x < 62; ++x) {  // a line one pixel high in the background above
        v.depth.at(x, 3) = far_wall;
        v.color.at(x, 3) = Rgba8{255, 0, std::uint8_t(x), 255};
    }
    for (const Splat splat : {Splat::mesh, Splat::mesh_holes}) {
        Target target(spec);
        ASSERT_TRUE(Reprojector(pool).reproject(v, target.t, splat));
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const bool surface = !codec::is_background(v.depth.at(x, y), spec.depth_convention);
                ASSERT_EQ(target.color.at(x, y), surface ? v.color.at(x, y) : (Rgba8{1, 2, 3, 255})) << x << "," << y << " splat " << int(splat);
            }
    }
}

// Eye-space distance of a window depth, through the inverse of the spec's projection, on its axis.
double distance_of(const ViewSpec& spec, float d) {
    const double ndc = spec.depth_range == DepthRange::minus_one_to_one ? 2.0 * d - 1.0 : d;
    const math::Vec4 eye = math::transform(*math::inverse(spec.projection), {0, 0, ndc, 1});
    return -eye[2] / eye[3];
}

TEST(Reprojection, ReversedDepthKeepsPositionsAtAFarNearRatioOfAMillion) {
    ThreadPool pool(1);
    // near 1e-4 m, far 100 m; a wall 50 m away, reprojected for an eye 10 m nearer. Standard float
    // depth at 50 m is 1 − 2e-6, a few float steps from 1: the wall lands metres off. Reversed keeps it.
    double error_m[2] = {0, 0};
    for (bool reversed : {false, true}) {
        const ViewSpec source = camera(64, {0, 0, 0}, reversed, 1e-4, 100.0);
        const DecodedView v = wall(source, 50.0);
        const ViewSpec nearer_eye = camera(64, {0, 0, -10.0}, reversed, 1e-4, 100.0);
        Target target(nearer_eye);
        ASSERT_TRUE(Reprojector(pool).reproject(v, target.t, Splat::point));
        ASSERT_NE(target.depth.at(32, 32), codec::far_depth(nearer_eye.depth_convention)) << "the wall is in the middle";
        error_m[reversed] = std::abs(distance_of(nearer_eye, target.depth.at(32, 32)) - 40.0);
    }
    std::printf("wall at 40 m after reprojection, far/near 1e6: standard depth %.4g m off, reversed %.4g m\n", error_m[0], error_m[1]);
    EXPECT_LT(error_m[1], 1e-3) << "reversed depth: within a millimetre at 40 m";
    EXPECT_GT(error_m[0], 100 * error_m[1]) << "standard depth: " << error_m[0] << " m off, reversed " << error_m[1] << " m";
}

TEST(Reprojection, SingularOrNonFiniteMatricesAreRefused) {
    ThreadPool pool(1);
    const ViewSpec spec = camera(16, {0, 0, 0}, true);
    const DecodedView v = wall(spec, 2.0);
    ViewSpec singular = spec;
    singular.view = math::Mat4{};  // all zeros
    Target a(singular);
    EXPECT_FALSE(Reprojector(pool).reproject(v, a.t, Splat::point));
    ViewSpec nan = spec;
    nan.projection[0] = std::nan("");
    Target b(nan);
    EXPECT_FALSE(Reprojector(pool).reproject(v, b.t, Splat::point));
}

// views.guard_band (CONFIG.md §3): a frame rendered for a screen grown by the band still covers the
// screen to its edges once the head has moved 8 cm; one rendered for the screen exactly leaves a rim.
TEST(Reprojection, AGuardBandLeavesNoRimWhenTheHeadHasMoved) {
    ThreadPool pool(2);
    auto j = test::cave_json();
    j["nodes"] = {{{"rank", 1}}};
    j["screens"] = nlohmann::json::array();
    j["screens"].push_back({{"name", "front"}, {"node", 1}, {"size", {160, 80}}, {"bottom_left", {-2, 0, -1.5}}, {"bottom_right", {2, 0, -1.5}},
                            {"top_left", {-2, 2, -1.5}}});
    const auto rim_holes = [&](double band) {
        auto c = test::valid_config(j);
        c.views.guard_band = band;
        const ViewSpec source = views::plan_views(c, views::HeadPose{math::translation(0, 1.0, 0)}).views.at(0).spec;
        c.views.guard_band = 0;  // what the node draws: the screen itself, for the moved head
        const ViewSpec screen = views::plan_views(c, views::HeadPose{math::translation(-0.08, 1.0, 0)}).views.at(0).spec;
        // A surface 1.5 m behind the screen, over the whole source view.
        DecodedView v;
        v.view.spec = source;
        v.color = Image<Rgba8>(source.width, source.height, Rgba8{0, 200, 0, 255});
        v.depth = Image<float>(source.width, source.height, depth_at(source, 3.0));
        Target target(screen);
        EXPECT_TRUE(Reprojector(pool).reproject(v, target.t, Splat::adaptive));
        std::size_t holes = 0;
        for (int y = 0; y < screen.height; ++y)
            for (int x : {0, 1, 2, screen.width - 3, screen.width - 2, screen.width - 1}) holes += target.color.at(x, y) == Rgba8{1, 2, 3, 255};
        return holes;
    };
    EXPECT_GT(rim_holes(0), 80u) << "without a band, the rim the moved head sees anew is empty";
    EXPECT_EQ(rim_holes(0.05), 0u);
}
