// What the wand tells the remote (CONFIG.md §4a): POINTER when the wand moved or its buttons or axes
// changed, never while untracked; the cut's plane through the tip, kept beyond it, in scene coordinates,
// only while `cut` is held and only when it moved.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "gateway/wand_outputs.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace hrr::math;

namespace {
views::WandState wand(Vec3 tip, double yaw_deg = 0, std::uint32_t buttons = 0, std::array<double, 2> axes = {0, 0}) {
    return {true, multiply(translation(tip[0], tip[1], tip[2]), rotation_about({0, 0, 0}, {0, 1, 0}, yaw_deg)), buttons, axes};
}
constexpr std::uint32_t cut = 1u << 4;
}  // namespace

TEST(WandOutputs, TheCutPlaneOfAWandAtTheOriginPointingAlongMinusZ) {
    EXPECT_EQ(cut_plane_in_room(identity()), (Plane{0, 0, 1, 0})) << "CONFIG.md §4a's own example: keeps z <= 0";
    const Plane ahead = cut_plane_in_room(translation(0, 1, -2));
    EXPECT_EQ(ahead, (Plane{0, 0, 1, 2})) << "through the tip at z = -2, keeping what lies beyond it";
    // In scene coordinates: a scene in millimetres placed 3 m further off.
    const Mat4 model = multiply(translation(0, 0, -3), Mat4{0.001, 0, 0, 0, 0, 0.001, 0, 0, 0, 0, 0.001, 0, 0, 0, 0, 1});
    const Plane scene = plane_in_scene(ahead, model);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(scene[i], (Plane{0, 0, 1, -1000})[i], 1e-9) << i;
    // A scene point on the room plane z = -2 is on it in the scene too.
    const Vec4 on = transform(*inverse(model), {0.3, 1.0, -2.0, 1});
    EXPECT_NEAR(scene[0] * on[0] + scene[1] * on[1] + scene[2] * on[2] + scene[3], 0, 1e-9);
    const Plane back = plane_in_room(scene, model);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(back[i], ahead[i], 1e-12);
}

TEST(WandOutputs, APointerWhenTheWandMovesOrItsButtonsChangeAndNeverUntracked) {
    config::InteractionConfig interaction;
    WandOutputs out(interaction, 0.001, 0.1);
    const Mat4 model = translation(0, 0, -1);
    const auto first = out.tick(wand({0, 1, 0}), model);
    ASSERT_TRUE(first.pointer);
    EXPECT_NEAR(first.pointer->pointer_to_scene[14], 1.0, 1e-12) << "(N · scene.to_room)⁻¹ · W";
    EXPECT_FALSE(out.tick(wand({0, 1, 0.0005}), model).pointer) << "under min_move_m";
    EXPECT_TRUE(out.tick(wand({0, 1, 0.002}), model).pointer);
    EXPECT_TRUE(out.tick(wand({0, 1, 0.002}, 0.5), model).pointer) << "turned beyond min_turn_deg";
    EXPECT_TRUE(out.tick(wand({0, 1, 0.002}, 0.5, 1), model).pointer) << "the trigger";
    EXPECT_TRUE(out.tick(wand({0, 1, 0.002}, 0.5, 1, {0.3, 0}), model).pointer) << "the joystick";
    EXPECT_FALSE(out.tick(wand({0, 1, 0.002}, 0.5, 1, {0.3, 0}), model).pointer);
    EXPECT_TRUE(out.tick(wand({0, 1, 0.002}, 0.5, 1, {0.3, 0}), translation(0, 0, -1.5)).pointer) << "flown: the wand moved in the scene";
    views::WandState lost = wand({5, 5, 5});
    lost.tracked = false;
    EXPECT_FALSE(out.tick(lost, model).pointer);
    out.link_up();
    EXPECT_TRUE(out.tick(wand({0, 1, 0.002}, 0.5, 1, {0.3, 0}), translation(0, 0, -1.5)).pointer) << "a new server hears it";
}

TEST(WandOutputs, TheCutFollowsTheWandWhileHeldAndStaysWhenReleased) {
    config::InteractionConfig interaction;  // cut: button 4
    WandOutputs out(interaction, 0.001, 0.1);
    EXPECT_FALSE(out.tick(wand({0, 1, -0.5}), identity()).clip_plane) << "not held";
    const auto held = out.tick(wand({0, 1, -0.5}, 0, cut), identity());
    ASSERT_TRUE(held.clip_plane);
    EXPECT_EQ(*held.clip_plane, (Plane{0, 0, 1, 0.5}));
    EXPECT_TRUE(out.tick(wand({0, 1, -0.5}, 0, cut), identity()).clip_plane) << "offered until the remote took it";
    out.cut_taken(*held.clip_plane);
    EXPECT_FALSE(out.tick(wand({0, 1, -0.5005}, 0, cut), identity()).clip_plane) << "moved less than min_move_m";
    const auto pushed = out.tick(wand({0, 1, -0.6}, 0, cut), identity());
    ASSERT_TRUE(pushed.clip_plane);
    EXPECT_NEAR((*pushed.clip_plane)[3], 0.6, 1e-12);
    out.cut_taken(*pushed.clip_plane);
    EXPECT_FALSE(out.tick(wand({0.4, 1, -0.9}, 30), identity()).clip_plane) << "released: the plane stays where it was";
}
