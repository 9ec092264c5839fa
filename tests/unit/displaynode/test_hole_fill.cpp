// Holes filled from an older frame (hole_fill.hpp): what a moved eye sees
// beyond the newest view's edge takes the older view's pixels, and only that;
// a disocclusion takes what the older view saw behind the occluder; what the
// newest shows as background stays background whatever the older view had
// there (a cut, a model flown away); without a perspective divide, or without
// an older view, nothing changes. Both depth conventions.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "displaynode/reproject/eye_reprojection.hpp"
#include "displaynode/reproject/hole_fill.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "tests/support/reprojection_target.hpp"
#include "tests/support/test_views.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using namespace hrr::protocol;

namespace {

constexpr Rgba8 background{1, 2, 3, 255};
constexpr Rgba8 newest_color{200, 0, 0, 255};
constexpr Rgba8 older_color{0, 200, 0, 255};

// A view from `eye` whose every pixel is a wall `z` ahead, in one colour (z 0: nothing but background).
DecodedView wall_from(const math::Vec3& eye, double z, Rgba8 color, bool reversed, int size = 64) {
    DecodedView v;
    v.view.spec = test::camera(size, eye, reversed);
    v.color = Image<Rgba8>(size, size, color);
    v.depth = Image<float>(size, size, z > 0 ? test::depth_at(v.view.spec, z) : codec::far_depth(v.view.spec.depth_convention));
    return v;
}

std::size_t count(const test::TargetImages& t, Rgba8 c) {
    std::size_t n = 0;
    for (int y = 0; y < t.color.height(); ++y)
        for (int x = 0; x < t.color.width(); ++x) n += t.color.at(x, y) == c;
    return n;
}

// The newest views drawn into `t` as an eye does, then the holes filled from `older`.
HoleFill draw_and_fill(ThreadPool& pool, test::TargetImages& t, const std::vector<const DecodedView*>& newest,
                       const std::vector<const DecodedView*>& older, Splat splat = Splat::adaptive) {
    Reprojector reprojector(pool);
    for (const DecodedView* v : newest) reprojector.reproject(*v, t.t, splat);
    return HoleFiller(pool).fill(t.t, newest, older, splat);
}

}  // namespace

TEST(HoleFill, WhatAMovedEyeSeesBeyondTheNewestViewsEdgeComesFromTheOlderView) {
    ThreadPool pool(2);
    for (bool reversed : {false, true})
    for (Splat splat : {Splat::point, Splat::adaptive, Splat::mesh, Splat::mesh_holes}) {
        // A wall 2 m ahead filling the newest view; the eye 0.5 m to the right sees 14 columns past its right edge,
        // which an older view from 1 m to the right covers.
        const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, reversed);
        const DecodedView older = wall_from({1, 0, 0}, 2, older_color, reversed);
        test::TargetImages t(test::camera(64, {0.5, 0, 0}, reversed), background);
        const HoleFill fill = draw_and_fill(pool, t, {&newest}, {&older}, splat);
        SCOPED_TRACE(testing::Message() << "reversed " << reversed << " splat " << int(splat));
        EXPECT_EQ(count(t, background), 0u);
        EXPECT_EQ(fill.filled, fill.holes);
        EXPECT_NEAR(double(fill.holes), 14.0 * 64, 2 * 64);
        for (int y = 0; y < 64; ++y) {
            EXPECT_EQ(t.color.at(40, y), newest_color) << "a pixel the newest view drew is never replaced";
            EXPECT_EQ(t.color.at(63, y), older_color);
            EXPECT_FALSE(codec::is_background(t.depth.at(63, y), t.t.spec.depth_convention)) << "the filled pixel's depth comes along";
        }
    }
}

TEST(HoleFill, TheNewestViewsBackgroundStaysBackgroundWhateverTheOlderViewHadThere) {
    ThreadPool pool(2);
    for (bool reversed : {false, true}) {
        // The wall is gone in the newest frame (cut away, flown aside): the older frame still has it.
        const DecodedView newest = wall_from({0, 0, 0}, 0, newest_color, reversed);
        const DecodedView older = wall_from({0, 0, 0}, 2, older_color, reversed);
        // Moved (directions do not change with a move): every direction is one the newest saw as background.
        test::TargetImages t(test::camera(64, {0.3, 0.1, -0.2}, reversed), background);
        const HoleFill fill = draw_and_fill(pool, t, {&newest}, {&older});
        EXPECT_EQ(fill.holes, 0u);
        EXPECT_EQ(count(t, background), 64u * 64u);
    }
}

TEST(HoleFill, ADisocclusionTakesWhatTheOlderViewSawBehindTheOccluder) {
    ThreadPool pool(2);
    // The newest view: a small near square (1 m ahead) before the far wall (4 m). From 0.3 m to the left, the
    // wall behind the square's right side shows: `points` leaves it open; the older view, taken from there, saw it.
    DecodedView newest = wall_from({0, 0, 0}, 4, newest_color, false);
    const float near = test::depth_at(newest.view.spec, 1);
    for (int y = 24; y < 40; ++y)
        for (int x = 24; x < 40; ++x) newest.depth.at(x, y) = near, newest.color.at(x, y) = Rgba8{0, 0, 200, 255};
    const DecodedView older = wall_from({-0.3, 0, 0}, 4, older_color, false);
    test::TargetImages t(test::camera(64, {-0.3, 0, 0}, false), background);
    Reprojector reprojector(pool);
    reprojector.reproject(newest, t.t, Splat::point);
    const std::size_t open = count(t, background);
    ASSERT_GT(open, 100u) << "the square's move leaves the wall behind it open";
    const HoleFill fill = HoleFiller(pool).fill(t.t, std::vector<const DecodedView*>{&newest}, std::vector<const DecodedView*>{&older},
                                                Splat::point);
    EXPECT_GE(fill.filled, open - 64) << "all but the rim's last column, which no view drew";
    EXPECT_GT(count(t, older_color), open - 64);
}

TEST(HoleFill, NothingChangesWithoutAnOlderViewOrWithoutAPerspectiveDivide) {
    ThreadPool pool(2);
    const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, false);
    const DecodedView older = wall_from({1, 0, 0}, 2, older_color, false);
    {
        test::TargetImages t(test::camera(64, {0.5, 0, 0}, false), background);
        const HoleFill fill = draw_and_fill(pool, t, {&newest}, {});
        EXPECT_EQ(fill.filled, 0u);
        EXPECT_GT(count(t, background), 10u * 64);
    }
    {
        // An orthographic older frame does not matter; an orthographic newest one cannot say where its background lies.
        DecodedView flat = newest;
        flat.view.spec.projection = math::Mat4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -0.1, 0, 0, 0, 0, 1};
        test::TargetImages t(test::camera(64, {0.5, 0, 0}, false), background);
        const HoleFill fill = draw_and_fill(pool, t, {&flat}, {&older});
        EXPECT_EQ(fill.filled, 0u);
        EXPECT_EQ(count(t, older_color), 0u);
    }
    {
        DecodedView broken = newest;
        broken.view.spec.view[3] = std::nan("");
        test::TargetImages t(test::camera(64, {0.5, 0, 0}, false), background);
        EXPECT_EQ(HoleFiller(pool).fill(t.t, std::vector<const DecodedView*>{&broken}, std::vector<const DecodedView*>{&older}, Splat::point).filled, 0u);
        EXPECT_EQ(count(t, older_color), 0u);
    }
}

TEST(HoleFill, TheCpuEyeFillsBeforeTheLocalLayerAndSaysWhatItFilled) {
    ThreadPool pool(2);
    const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, true);
    const DecodedView older = wall_from({1, 0, 0}, 2, older_color, true);
    const std::vector<const DecodedView*> views{&newest}, olders{&older};
    test::TargetImages t(test::camera(64, {0.5, 0, 0}, true), background);
    CpuEyeReprojection eye(pool);
    eye.draw({nullptr, views, Splat::adaptive, background, nullptr, {}, std::nullopt, olders}, t.t);
    EXPECT_GT(eye.last_fill().filled, 10u * 64);
    EXPECT_EQ(count(t, background), 0u);
    eye.draw({nullptr, views, Splat::adaptive, background, nullptr}, t.t);
    EXPECT_EQ(eye.last_fill().filled, 0u);
    EXPECT_GT(count(t, background), 10u * 64);
}

TEST(HoleFill, AnOlderViewThatLooksElsewhereIsNotDrawn) {
    ThreadPool pool(2);
    // A cube layout's frame before: the face ahead covers the rim, the face behind the eye cannot.
    const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, false);
    const DecodedView ahead = wall_from({1, 0, 0}, 2, older_color, false);
    DecodedView behind = wall_from({1, 0, 0}, 2, Rgba8{9, 9, 9, 255}, false);
    behind.view.spec.view = math::look_at({1, 0, 0}, {1, 0, 1}, {0, 1, 0});
    test::TargetImages t(test::camera(64, {0.5, 0, 0}, false), background);
    const HoleFill fill = draw_and_fill(pool, t, {&newest}, {&behind, &ahead});
    EXPECT_EQ(fill.views_drawn, 1u);
    EXPECT_EQ(fill.filled, fill.holes);
    EXPECT_EQ(count(t, background), 0u);
}

TEST(HoleFill, ThePartOfAnOlderViewDrawnFillsAsTheWholeViewWould) {
    ThreadPool pool(2);
    for (bool reversed : {false, true})
    for (Splat splat : {Splat::adaptive, Splat::mesh}) {
        SCOPED_TRACE(testing::Message() << "reversed " << reversed << " splat " << int(splat));
        // The older view's pixels in two colours by column, so that a column drawn in the wrong place shows.
        const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, reversed, 96);
        DecodedView older = wall_from({1, 0, 0}, 2, older_color, reversed, 96);
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) older.color.at(x, y) = Rgba8{std::uint8_t(x), std::uint8_t(y), 7, 255};
        test::TargetImages t(test::camera(96, {0.5, 0, 0}, reversed), background);
        const HoleFill fill = draw_and_fill(pool, t, {&newest}, {&older}, splat);
        ASSERT_GT(fill.filled, 0u);
        EXPECT_LT(fill.source_pixels, 96u * 96u) << "only the part near the rim is drawn";
        test::TargetImages whole(t.t.spec, background);
        Reprojector(pool).reproject(older, whole.t, splat);
        std::size_t compared = 0;
        for (int y = 0; y < 96; ++y)
            for (int x = 70; x < 96; ++x) {
                if (t.color.at(x, y) == newest_color) continue;
                ++compared;
                ASSERT_EQ(t.color.at(x, y), whole.color.at(x, y)) << x << "," << y;
                ASSERT_EQ(t.depth.at(x, y), whole.depth.at(x, y)) << x << "," << y;
            }
        EXPECT_EQ(compared, fill.filled);
    }
}

namespace {

// A view from `eye` looking along `forward`, every pixel a surface `z` ahead and coloured by its own column
// and row, so that a pixel taken from the wrong place, or upside down, shows.
DecodedView lattice_from(const math::Vec3& eye, const math::Vec3& forward, double z, bool reversed, int size) {
    DecodedView v = wall_from(eye, z, newest_color, reversed, size);
    v.view.spec.view = math::look_at(eye, {eye[0] + forward[0], eye[1] + forward[1], eye[2] + forward[2]}, {0, 1, 0});
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) v.color.at(x, y) = Rgba8{std::uint8_t(2 * x), std::uint8_t(3 * y), std::uint8_t(x ^ y), 255};
    return v;
}

}  // namespace

TEST(HoleFill, AnEyeMovedUpAndPitchedTakesItsRimAboveFromTheOlderViewAsThatViewShowsIt) {
    ThreadPool pool(2);
    for (bool reversed : {false, true}) {
        SCOPED_TRACE(testing::Message() << "reversed " << reversed);
        // The newest view straight ahead; the eye 0.3 m higher and pitched up sees past its top edge; the frame
        // before was taken from higher still, pitched further and turned a little. Nothing here is symmetric, and
        // only a band of the older view's rows comes near the holes.
        const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, reversed, 96);
        const DecodedView older = lattice_from({0.05, 0.4, 0}, {0.1, 0.3, -1}, 2, reversed, 96);
        test::TargetImages t(test::camera(96, {0, 0.3, 0}, reversed), background);
        t.t.spec.view = math::look_at({0, 0.3, 0}, {0, 0.45, -1}, {0, 1, 0});
        const HoleFill fill = draw_and_fill(pool, t, {&newest}, {&older});
        ASSERT_GT(fill.filled, 96u * 8);
        EXPECT_LT(fill.source_pixels, 96u * 96u) << "the part of the older view near the rim";
        // The filled pixels are the older view's own reprojection there, pixel for pixel; the newest's are kept.
        test::TargetImages whole(t.t.spec, background);
        Reprojector(pool).reproject(older, whole.t, Splat::adaptive);
        std::size_t filled = 0, top = 0, bottom = 0;
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) {
                if (t.color.at(x, y) == newest_color || t.color.at(x, y) == background) continue;
                ++filled;
                (y < 48 ? top : bottom) += 1;
                ASSERT_EQ(t.color.at(x, y), whole.color.at(x, y)) << x << "," << y;
                ASSERT_EQ(t.depth.at(x, y), whole.depth.at(x, y)) << x << "," << y;
            }
        EXPECT_EQ(filled, fill.filled);
        EXPECT_GT(top, 4 * bottom) << "the rim the eye turned toward is the top";
        EXPECT_EQ(t.color.at(10, 90), newest_color);
    }
}

TEST(HoleFill, WhatTheTicksCutRemovesStaysHiddenWhereTheOlderViewFilled) {
    ThreadPool pool(2);
    // The rim of the eye 0.5 m to the right covers room x from 1.155 to 1.655 m on the wall: the frame before
    // fills it, and the tick's plane cuts away x > 1.4 (columns 57 on) there, as it does what the newest drew.
    const DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, false);
    const DecodedView older = wall_from({1, 0, 0}, 2, older_color, false);
    const std::vector<const DecodedView*> views{&newest}, olders{&older};
    test::TargetImages t(test::camera(64, {0.5, 0, 0}, false), background);
    CpuEyeReprojection eye(pool);
    eye.draw({nullptr, views, Splat::adaptive, background, nullptr, {1, 0, 0, -1.4}, std::nullopt, olders}, t.t);
    EXPECT_GT(eye.last_fill().filled, 10u * 64);
    for (int y = 0; y < 64; ++y) {
        EXPECT_EQ(t.color.at(40, y), newest_color);
        EXPECT_EQ(t.color.at(53, y), older_color) << "filled, before the plane";
        EXPECT_EQ(t.color.at(61, y), background) << "filled, then cut away";
    }
}

TEST(HoleFill, WhereTheNewestViewSawBackgroundIsJudgedInItsOwnPixelsNotMirrored) {
    ThreadPool pool(2);
    for (bool reversed : {false, true}) {
        SCOPED_TRACE(testing::Message() << "reversed " << reversed);
        // The newest view has its wall in its top-left quarter only; the eye is where it was, turned 6° right,
        // so that only its right rim lies outside the newest view. The older view, turned 12°, has a wall everywhere.
        DecodedView newest = wall_from({0, 0, 0}, 2, newest_color, reversed, 96);
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x)
                if (x >= 48 || y >= 48) newest.depth.at(x, y) = codec::far_depth(newest.view.spec.depth_convention);
        DecodedView older = wall_from({0, 0, 0}, 2, older_color, reversed, 96);
        older.view.spec.view = math::look_at({0, 0, 0}, {std::tan(12 * M_PI / 180), 0, -1}, {0, 1, 0});
        test::TargetImages t(test::camera(96, {0, 0, 0}, reversed), background);
        t.t.spec.view = math::look_at({0, 0, 0}, {std::tan(6 * M_PI / 180), 0, -1}, {0, 1, 0});
        const HoleFill fill = draw_and_fill(pool, t, {&newest}, {&older});
        // 6° of a 60° view: about 10 columns at the right are outside the newest view, and slivers at the top and
        // bottom of the turned side (a turned frustum's far corners reach past the newest's top and bottom edges):
        // only those are filled.
        EXPECT_GT(fill.filled, 9u * 96);
        EXPECT_LT(fill.filled, 14u * 96);
        for (int y = 0; y < 96; ++y) {
            if (y >= 6 && y < 90) {
                EXPECT_EQ(t.color.at(70, y), background) << "the newest's background, right half, row " << y;
            }
            EXPECT_EQ(t.color.at(94, y), older_color) << "beyond the newest's right edge, row " << y;
        }
        for (int x = 0; x < 80; ++x) EXPECT_NE(t.color.at(x, 80), older_color) << "the newest's background, lower half, column " << x;
    }
}
