#pragma once
// Navigation (CONFIG.md §4a): the room transform N that the flystick applies on
// top of scene.to_room, so that every view's model is N · scene.to_room. A state
// machine with no clock and no I/O: the gateway steps it at every pose tick with
// the tick's dt, the eyes' midpoint and the wand, and sends the result with the
// tick, so that every node reprojects the newest frame to the same N at the
// local rate, however slow the remote is.

#include <array>
#include <cstdint>
#include <optional>

#include "common/config/cluster_config.hpp"
#include "common/math/mat4.hpp"
#include "common/math/vec3.hpp"

namespace hrr::views {

// The wand at one tick: W, its pointer in the room (through tracker_to_room and
// interaction.wand_to_pointer), pointing along its −z, its origin the tip.
struct WandState {
    bool tracked = false;  // untracked: its pose is not used, its buttons and axes are
    math::Mat4 pointer_to_room = math::identity();
    std::uint32_t buttons = 0;         // bit k: button k (0: the trigger)
    std::array<double, 2> axes{0, 0};  // joystick x (right positive), y (forward positive), in [−1, 1]
    bool operator==(const WandState&) const = default;
};

// Where W points: its −z axis in the room (unit).
math::Vec3 pointing_of(const math::Mat4& pointer_to_room);
// A joystick component as navigation counts it: under 0.1 in magnitude (or not finite) it is 0.
double without_dead_zone(double axis);
constexpr double max_tick_s = 0.1;

class Navigation {
public:
    explicit Navigation(const config::InteractionConfig& interaction);

    // One tick, `dt_s` after the last (at most max_tick_s counts), `eyes_middle` the eyes' midpoint.
    void step(double dt_s, const math::Vec3& eyes_middle, const WandState& wand);
    // N back to the identity: the reset button, POST /actions reset_navigation, a new scene.to_room.
    // During a grab the grab goes on from here (N₀ = I, W₀ = the wand now).
    void reset();

    const math::Mat4& transform() const { return n_; }
    bool grabbing() const { return grab_held_; }

private:
    bool held(int button, const WandState& wand) const { return (wand.buttons >> button) & 1u; }
    void fly(double dt_s, const math::Vec3& eyes_middle, const WandState& wand);
    void grab(const WandState& wand);
    void keep_rigid();

    config::InteractionConfig config_;
    math::Mat4 n_ = math::identity();
    bool reset_held_ = false;
    bool grab_held_ = false;
    // While grabbing: the wand and N at the press (or when the wand was tracked again).
    bool grab_based_ = false;
    math::Mat4 w0_inverse_ = math::identity();
    math::Mat4 n0_ = math::identity();
    std::optional<math::Mat4> last_wand_;
};

}  // namespace hrr::views
