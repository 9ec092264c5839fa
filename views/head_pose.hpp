#pragma once
// The tracked head and the eyes it carries (CONFIG.md §2): the eyes' midpoint
// is the head pose applied to tracking.eye_offset_m, and the eyes sit half the
// eye separation to either side along the head's own +x axis.

#include "common/config/cluster_config.hpp"
#include "common/math/mat4.hpp"
#include "common/math/vec3.hpp"

namespace hrr::views {

struct HeadPose {
    math::Mat4 head_to_room = math::identity();  // rigid: the head body's frame in room metres
};

struct Eyes {
    math::Vec3 middle, left, right;
    math::Vec3 head_x, head_y, head_z;  // the head's axes in the room (unit)
};

// tracking.head at tracking.head_yaw_deg, counter-clockwise about +y.
HeadPose static_head(const config::TrackingConfig& tracking);
Eyes eyes_of(const HeadPose& pose, const math::Vec3& eye_offset, double eye_separation);
// Two rigid poses farther apart than tracking.min_move_m, or turned against each other by more than
// tracking.min_turn_deg (either limit reached counts): what makes a new request, POINTER or cut worth sending.
bool moved_beyond(const math::Mat4& a, const math::Mat4& b, double min_move_m, double min_turn_deg);

}  // namespace hrr::views
