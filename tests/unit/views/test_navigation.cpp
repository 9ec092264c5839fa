// CONFIG.md §4a's navigation, against its formulas written out independently here: flying along
// the pointer, walking level, turning about the eyes, grab, reset, an untracked wand, the dead
// zone, the longest tick, and a long flight that must stay rigid.
#include <gtest/gtest.h>

#include <cmath>

#include "common/math/camera.hpp"
#include "views/navigation.hpp"

using namespace hrr;
using namespace hrr::math;
using hrr::views::Navigation;
using hrr::views::WandState;

namespace {

constexpr double tick = 1.0 / 60;

config::InteractionConfig interaction(config::NavigationMode mode = config::NavigationMode::fly) {
    config::InteractionConfig c;
    c.navigation = mode;
    return c;  // 1 m/s, 45°/s, grab 1, reset 2
}

// A wand at `tip`, pointing along -z turned by `yaw` about +y and then `pitch` up.
WandState wand_at(Vec3 tip, double yaw_deg = 0, double pitch_deg = 0, std::array<double, 2> axes = {0, 0}, std::uint32_t buttons = 0) {
    const Mat4 pose = multiply(translation(tip[0], tip[1], tip[2]),
                               multiply(rotation_about({0, 0, 0}, {0, 1, 0}, yaw_deg), rotation_about({0, 0, 0}, {1, 0, 0}, pitch_deg)));
    return WandState{true, pose, buttons, axes};
}

void expect_near(const Mat4& actual, const Mat4& expected, const char* what = "") {
    for (std::size_t i = 0; i < 16; ++i) EXPECT_NEAR(actual[i], expected[i], 1e-9) << what << " (entry " << i << ")";
}

void run(Navigation& n, const WandState& wand, int ticks, Vec3 eyes = {0, 1.7, 0}) {
    for (int i = 0; i < ticks; ++i) n.step(tick, eyes, wand);
}

}  // namespace

TEST(Navigation, FullForwardForASecondFliesOneMetreAlongThePointer) {
    Navigation n(interaction());
    run(n, wand_at({0.2, 1.2, -0.3}, 0, 0, {0, 1}), 60);
    // The viewer moved 1 m along -z: the scene 1 m along +z.
    expect_near(n.transform(), translation(0, 0, 1));
    Navigation up(interaction());
    run(up, wand_at({0, 1, 0}, 90, 30, {0, -0.5}), 60);  // pointing left (-x) and up, pulled back halfway
    const Vec3 w{-std::cos(M_PI / 6), std::sin(M_PI / 6), 0};
    expect_near(up.transform(), translation(0.5 * w[0], 0.5 * w[1], 0.5 * w[2]));
}

TEST(Navigation, ATickThatFliesAndTurnsTranslatesFirstThenTurnsAboutTheEyes) {
    Navigation n(interaction());
    const Vec3 eyes{0.2, 1.6, -0.1};
    const Mat4 start = translation(0.5, 0, -1);  // where an earlier flight left it
    n.step(0.0, eyes, wand_at({0, 1, 0}));
    Navigation fresh(interaction());
    // Grab from the identity to `start`, release, then one tick of both axes.
    fresh.step(tick, eyes, wand_at({0, 1, 0}, 0, 0, {}, 1u << 1));
    fresh.step(tick, eyes, WandState{true, multiply(start, wand_at({0, 1, 0}).pointer_to_room), 1u << 1, {0, 0}});
    expect_near(fresh.transform(), start, "grabbed to the start");
    const WandState both = wand_at({0, 1, 0}, 0, 0, {0.5, 0.8});
    fresh.step(tick, eyes, both);
    // CONFIG.md §4a: N <- T(-c1 speed dt w) N, then N <- T(h) R_y(c0 turn dt) T(-h) N.
    const double d = -0.8 * 1.0 * tick;
    const Mat4 flown = multiply(translation(0, 0, -d), start);  // w = (0, 0, -1)
    expect_near(fresh.transform(), multiply(rotation_about(eyes, {0, 1, 0}, 0.5 * 45 * tick), flown));
}

TEST(Navigation, WalkingKeepsTheViewerLevel) {
    Navigation n(interaction(config::NavigationMode::walk));
    run(n, wand_at({0, 1, 0}, 0, -45, {0, 1}), 60);  // pointing down and forward
    expect_near(n.transform(), translation(0, 0, 1), "the full speed, horizontally");
    Navigation down(interaction(config::NavigationMode::walk));
    run(down, wand_at({0, 1, 0}, 0, -90, {0, 1}), 60);  // straight down: no horizontal direction
    expect_near(down.transform(), identity());
}

TEST(Navigation, PushingRightTurnsTheViewerRightAboutTheEyes) {
    Navigation n(interaction());
    const Vec3 eyes{0.3, 1.7, -0.2};
    run(n, wand_at({0, 1, 0}, 0, 0, {1, 0}), 60, eyes);
    expect_near(n.transform(), rotation_about(eyes, {0, 1, 0}, 45));
    // What was straight ahead of the eyes is now to their left: the viewer turned right.
    const Vec4 ahead = transform(n.transform(), {eyes[0], eyes[1], eyes[2] - 1, 1});
    EXPECT_LT(ahead[0], eyes[0] - 0.5);
    EXPECT_NEAR(ahead[1], eyes[1], 1e-12);
}

TEST(Navigation, SmallDeflectionsAreTheDeadZoneAndNoneIgnoresTheJoystick) {
    Navigation n(interaction());
    run(n, wand_at({0, 1, 0}, 0, 0, {0.09, -0.099}), 60);
    expect_near(n.transform(), identity());
    EXPECT_EQ(views::without_dead_zone(0.1), 0.1) << "0.1 itself counts, unscaled";
    EXPECT_EQ(views::without_dead_zone(std::nan("")), 0.0);
    Navigation none(interaction(config::NavigationMode::none));
    run(none, wand_at({0, 1, 0}, 0, 0, {1, 1}), 60);
    expect_near(none.transform(), identity());
}

TEST(Navigation, ATickCountsAtMostATenthOfASecond) {
    Navigation n(interaction());
    n.step(5.0, {0, 1.7, 0}, wand_at({0, 1, 0}, 0, 0, {0, 1}));
    expect_near(n.transform(), translation(0, 0, 0.1));
    n.step(-1.0, {0, 1.7, 0}, wand_at({0, 1, 0}, 0, 0, {0, 1}));
    expect_near(n.transform(), translation(0, 0, 0.1), "time never runs backwards");
}

TEST(Navigation, GrabbingCarriesTheSceneWithTheWand) {
    Navigation n(interaction());
    run(n, wand_at({0, 1, 0}, 0, 0, {0, 1}), 30);  // half a metre flown first: N0 is not the identity
    const Mat4 n0 = n.transform();
    const WandState pressed = wand_at({0.1, 1.2, -0.4}, 10, 0, {0, 1}, 1u << 1);
    n.step(tick, {0, 1.7, 0}, pressed);
    EXPECT_TRUE(n.grabbing());
    expect_near(n.transform(), n0, "at the press nothing moves, and the joystick is ignored");
    const WandState moved = wand_at({0.4, 1.0, -0.5}, 40, 20, {1, 1}, 1u << 1);
    n.step(tick, {0, 1.7, 0}, moved);
    const Mat4 expected = multiply(moved.pointer_to_room, multiply(*inverse(pressed.pointer_to_room), n0));
    expect_near(n.transform(), expected);
    // Released: N stays where the grab left it.
    n.step(tick, {0, 1.7, 0}, wand_at({0.4, 1.0, -0.5}, 40, 20));
    EXPECT_FALSE(n.grabbing());
    expect_near(n.transform(), expected);
}

TEST(Navigation, ResetIsTheIdentityAndDuringAGrabRebasesIt) {
    Navigation n(interaction());
    run(n, wand_at({0, 1, 0}, 0, 0, {1, 1}), 30);
    n.step(tick, {0, 1.7, 0}, wand_at({0, 1, 0}, 0, 0, {}, 1u << 2));
    expect_near(n.transform(), identity());
    const std::uint32_t grab = 1u << 1, reset = 1u << 2;
    n.step(tick, {0, 1.7, 0}, wand_at({0, 1, 0}, 0, 0, {}, 0));
    n.step(tick, {0, 1.7, 0}, wand_at({0, 1, 0}, 0, 0, {}, grab));
    n.step(tick, {0, 1.7, 0}, wand_at({0.5, 1, 0}, 0, 0, {}, grab));
    expect_near(n.transform(), translation(0.5, 0, 0));
    n.step(tick, {0, 1.7, 0}, wand_at({0.5, 1, 0}, 0, 0, {}, grab | reset));
    expect_near(n.transform(), identity(), "N0 = I and W0 = W");
    n.step(tick, {0, 1.7, 0}, wand_at({0.7, 1, 0}, 0, 0, {}, grab | reset));
    expect_near(n.transform(), translation(0.2, 0, 0), "the grab goes on from the reset; a held reset does not repeat");
    n.reset();
    expect_near(n.transform(), identity(), "the action resets too");
}

TEST(Navigation, AnUntrackedWandTurnsButNeitherFliesNorGrabs) {
    Navigation n(interaction());
    WandState lost = wand_at({0, 1, 0}, 0, 0, {1, 1});
    lost.tracked = false;
    run(n, lost, 60);
    expect_near(n.transform(), rotation_about({0, 1.7, 0}, {0, 1, 0}, 45));
    // A grab in progress keeps N while the wand is lost and re-bases when it is seen again.
    Navigation g(interaction());
    const std::uint32_t grab = 1u << 1;
    g.step(tick, {0, 1.7, 0}, wand_at({0, 1, 0}, 0, 0, {}, grab));
    g.step(tick, {0, 1.7, 0}, wand_at({0.3, 1, 0}, 0, 0, {}, grab));
    WandState gone = wand_at({5, 5, 5}, 0, 0, {}, grab);
    gone.tracked = false;
    g.step(tick, {0, 1.7, 0}, gone);
    expect_near(g.transform(), translation(0.3, 0, 0));
    g.step(tick, {0, 1.7, 0}, wand_at({2, 1, 0}, 0, 0, {}, grab));
    expect_near(g.transform(), translation(0.3, 0, 0), "seen again elsewhere: no jump");
    g.step(tick, {0, 1.7, 0}, wand_at({2.1, 1, 0}, 0, 0, {}, grab));
    expect_near(g.transform(), translation(0.4, 0, 0));
}

TEST(Navigation, AnHourOfFlyingAndTurningStaysRigid) {
    Navigation n(interaction());
    const WandState wand = wand_at({0.1, 1.3, -0.2}, 17, -8, {0.7, 0.9});
    for (int i = 0; i < 60 * 3600; ++i) n.step(tick, {0, 1.7, 0}, wand);
    const Mat4& m = n.transform();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double d = 0;
            for (int k = 0; k < 3; ++k) d += at(m, k, a) * at(m, k, b);
            EXPECT_NEAR(d, a == b ? 1.0 : 0.0, 1e-12);
        }
    EXPECT_NEAR(determinant(m), 1.0, 1e-12);
    EXPECT_TRUE(all_finite(m));
}
