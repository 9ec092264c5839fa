#pragma once
// What the wand tells the remote (CONFIG.md §4a), decided once a tick with no I/O: POINTER (pointer 0,
// the wand in scene coordinates (N · scene.to_room)⁻¹ · W) whenever it moved beyond tracking.min_move_m /
// min_turn_deg or its buttons or axes changed, never while the wand is untracked; and, while the `cut`
// button is held, the clipping plane through the wand's tip with normal w (room plane (−w, w·tip), kept
// beyond the tip), in scene coordinates, whenever it moved beyond the same limits. Released, the plane stays.

#include <array>
#include <optional>

#include "common/config/cluster_config.hpp"
#include "protocol/messages.hpp"
#include "views/navigation.hpp"

namespace hrr::gateway {

using Plane = std::array<double, 4>;  // a·x + b·y + c·z + d <= 0 is kept

// The room plane of CONFIG.md §4a's cut for a wand W: (−w, w·tip).
Plane cut_plane_in_room(const math::Mat4& pointer_to_room);
// A room plane as the row vector p · model (model: scene → room), normalised so that (a, b, c) has
// length 1: the same plane in scene coordinates. And back, with the model's inverse.
Plane plane_in_scene(const Plane& room, const math::Mat4& model);
Plane plane_in_room(const Plane& scene, const math::Mat4& model);

class WandOutputs {
public:
    WandOutputs(const config::InteractionConfig& interaction, double min_move_m, double min_turn_deg);

    struct Messages {
        std::optional<protocol::Pointer> pointer;
        std::optional<Plane> clip_plane;  // in scene coordinates, for the remote's `clip_plane`
    };
    // One tick: the wand, and the model N · scene.to_room the views are planned with. A clip plane
    // is offered again each tick until cut_taken() says the remote got it.
    Messages tick(const views::WandState& wand, const math::Mat4& model);
    void cut_taken(const Plane& scene_plane) { plane_sent_ = scene_plane; }
    // A new link: its server has heard no POINTER of ours yet.
    void link_up() { pointer_sent_.reset(); }

private:
    config::InteractionConfig interaction_;
    double min_move_m_, min_turn_deg_;
    std::optional<protocol::Pointer> pointer_sent_;
    std::optional<Plane> plane_sent_;  // in scene coordinates
};

}  // namespace hrr::gateway
