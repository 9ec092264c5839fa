#include "gateway/wand_outputs.hpp"

#include <algorithm>
#include <cmath>

#include "views/head_pose.hpp"

namespace hrr::gateway {

using namespace math;

namespace {
Plane row_times(const Plane& p, const Mat4& m) {
    Plane out{};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) out[std::size_t(col)] += p[std::size_t(row)] * at(m, row, col);
    const double length = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
    if (length > 0)
        for (double& v : out) v /= length;
    return out;
}

// Normals turned against each other by more than min_turn_deg, or the planes offset by more than min_move_m.
bool plane_moved(const Plane& a, const Plane& b, double min_move_m, double min_turn_deg) {
    const double cosine = std::clamp(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], -1.0, 1.0);
    return std::acos(cosine) * 180 / M_PI >= min_turn_deg || std::abs(a[3] - b[3]) >= min_move_m;
}
}  // namespace

Plane cut_plane_in_room(const Mat4& w_pose) {
    const Vec3 w = views::pointing_of(w_pose);
    const Vec3 tip{w_pose[12], w_pose[13], w_pose[14]};
    return {-w[0], -w[1], -w[2], dot(w, tip)};
}

Plane plane_in_scene(const Plane& room, const Mat4& model) { return row_times(room, model); }

Plane plane_in_room(const Plane& scene, const Mat4& model) {
    const auto inverse = math::inverse(model);
    return inverse ? row_times(scene, *inverse) : scene;
}

WandOutputs::WandOutputs(const config::InteractionConfig& interaction, double min_move_m, double min_turn_deg)
    : interaction_(interaction), min_move_m_(min_move_m), min_turn_deg_(min_turn_deg) {}

WandOutputs::Messages WandOutputs::tick(const views::WandState& wand, const Mat4& model) {
    Messages out;
    if (!wand.tracked) return out;
    const auto to_scene = math::inverse(model);
    if (!to_scene) return out;
    const protocol::Pointer pointer{0, wand.buttons, wand.axes, multiply(*to_scene, wand.pointer_to_room)};
    // Compared in the room with today's model, so that metres and degrees mean what tracking.* says.
    const bool pointer_due = !pointer_sent_ || pointer_sent_->buttons != pointer.buttons || pointer_sent_->axes != pointer.axes ||
                             views::moved_beyond(multiply(model, pointer_sent_->pointer_to_scene), wand.pointer_to_room, min_move_m_, min_turn_deg_);
    if (pointer_due) {
        pointer_sent_ = pointer;
        out.pointer = pointer;
    }
    if ((wand.buttons >> interaction_.cut_button) & 1u) {
        const Plane room = cut_plane_in_room(wand.pointer_to_room);
        if (!plane_sent_ || plane_moved(plane_in_room(*plane_sent_, model), room, min_move_m_, min_turn_deg_))
            out.clip_plane = plane_in_scene(room, model);
    }
    return out;
}

}  // namespace hrr::gateway
