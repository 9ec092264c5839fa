// The wand menu's geometry (views/menu_panel.hpp): placed level before the head and facing it, the
// ray meeting it only from the front and ahead of the tip, entries in one column top first.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "views/menu_panel.hpp"

using namespace hrr;
using views::MenuPanel;

namespace {
math::Mat4 pointer_at(const math::Vec3& tip) { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, tip[0], tip[1], tip[2], 1}; }
math::Vec3 column(const math::Mat4& m, int c) { return {math::at(m, 0, c), math::at(m, 1, c), math::at(m, 2, c)}; }
}  // namespace

TEST(MenuPanel, OpensLevelBeforeTheEyesFacingThem) {
    const math::Vec3 eyes{0.2, 1.6, 0.1};
    const math::Mat4 panel = MenuPanel::placed_for(math::translation(0.2, 1.6, 0.1), eyes);
    const math::Vec3 centre = column(panel, 3);
    EXPECT_NEAR(centre[0], 0.2, 1e-12);
    EXPECT_NEAR(centre[1], 1.6 - MenuPanel::below_m, 1e-12);
    EXPECT_NEAR(centre[2], 0.1 - MenuPanel::ahead_m, 1e-12);
    EXPECT_NEAR(column(panel, 2)[2], 1.0, 1e-12) << "its front toward the user";
    EXPECT_NEAR(column(panel, 1)[1], 1.0, 1e-12) << "upright";
    // A head turned 90° to its left and pitched down 60°: the panel still level, off to the user's left.
    math::Mat4 turned = math::identity();
    const double c = std::cos(M_PI / 3), s = std::sin(M_PI / 3);
    // yaw +90° (looking along −x), then pitch −60°: −z of the head = (−cos 60°, −sin 60°, 0)
    turned = {0, 0, -1, 0, -s, c, 0, 0, c, s, 0, 0, 0, 1.6, 0, 1};
    const math::Mat4 left = MenuPanel::placed_for(turned, {0, 1.6, 0});
    EXPECT_NEAR(column(left, 3)[0], -MenuPanel::ahead_m, 1e-12);
    EXPECT_NEAR(column(left, 1)[1], 1.0, 1e-12);
    EXPECT_NEAR(column(left, 2)[0], 1.0, 1e-12);
    // Looking straight down: ahead is where the head's up points, never a degenerate panel.
    const math::Mat4 down{1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 1.6, 0, 1};  // −z of the head = (0, −1, 0), its up = (0, 0, −1)
    const math::Mat4 below = MenuPanel::placed_for(down, {0, 1.6, 0});
    EXPECT_NEAR(column(below, 3)[2], -MenuPanel::ahead_m, 1e-12);
    EXPECT_FALSE(math::is_singular(below));
    // Looking straight up: the head's up then points behind it; the panel goes ahead all the same.
    const math::Mat4 up{1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1.6, 0, 1};  // −z of the head = (0, 1, 0), its up = (0, 0, 1)
    EXPECT_NEAR(column(MenuPanel::placed_for(up, {0, 1.6, 0}), 3)[2], -MenuPanel::ahead_m, 1e-12);
}

TEST(MenuPanel, TheRayMeetsItFromTheFrontAheadOfTheTipOnly) {
    const math::Mat4 panel = MenuPanel::placed_for(math::translation(0, 1.6, 0), {0, 1.6, 0});
    const std::size_t n = 6;
    const auto r = MenuPanel::entry_rect(2, n);
    const math::Vec3 centre = column(panel, 3);
    const double x = (r[0] + r[2]) / 2 + 0.05, y = (r[1] + r[3]) / 2;
    // A wand 0.3 m behind the panel's plane (toward the user), pointing along −z at entry 2.
    const auto hit = MenuPanel::ray_hit(panel, pointer_at({centre[0] + x, centre[1] + y, centre[2] + 0.3}), n);
    ASSERT_TRUE(hit);
    EXPECT_NEAR((*hit)[0], x, 1e-12);
    EXPECT_NEAR((*hit)[1], y, 1e-12);
    EXPECT_EQ(MenuPanel::entry_at(*hit, n), 2u);
    EXPECT_FALSE(MenuPanel::ray_hit(panel, pointer_at({centre[0] + x, centre[1] + y, centre[2] - 0.3}), n)) << "its tip beyond the panel";
    math::Mat4 back = pointer_at({centre[0], centre[1], centre[2] - 0.3});
    math::at(back, 2, 2) = -1, math::at(back, 0, 0) = -1;  // pointing along +z, at the panel's back
    EXPECT_FALSE(MenuPanel::ray_hit(panel, back, n));
    EXPECT_FALSE(MenuPanel::ray_hit(panel, pointer_at({centre[0] + 1, centre[1], centre[2] + 0.3}), n)) << "beside it";
    EXPECT_FALSE(MenuPanel::entry_at({0, MenuPanel::height_m(n) / 2 - 0.001}, n)) << "the title row is no entry";
}

TEST(MenuPanel, EntriesStackTopFirstWithinThePanel) {
    const std::size_t n = 5;
    for (std::size_t i = 0; i + 1 < n; ++i) {
        const auto a = MenuPanel::entry_rect(i, n), b = MenuPanel::entry_rect(i + 1, n);
        EXPECT_NEAR(a[1], b[3], 1e-12) << "entry " << i + 1 << " right below entry " << i;
        EXPECT_NEAR(a[3] - a[1], MenuPanel::row_m, 1e-12);
    }
    EXPECT_GE(MenuPanel::entry_rect(n - 1, n)[1], -MenuPanel::height_m(n) / 2 - 1e-12);
}
