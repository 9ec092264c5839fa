#pragma once
// Turning a tracker's body pose into a head pose in the room (CONFIG.md §4):
// the pose must be finite, within 1 km of the origin, and its rotation proper (|RᵀR − I| ≤ 1e-3 and
// det R > 0), checked before tracker_to_room is applied; anything else is
// dropped and counted by the caller, and the last good pose stays.

#include <array>
#include <optional>
#include <span>
#include <string>

#include "common/math/mat4.hpp"

namespace hrr::gateway::tracking {

// A rigid tracker-space pose from a column-major rotation and a position in metres; nullopt with `why`.
std::optional<math::Mat4> checked_pose(const std::array<double, 9>& rotation, const std::array<double, 3>& position_m, std::string* why);
// The same for a column-major 4×4 (JSON datagrams): its last row must be 0 0 0 1.
std::optional<math::Mat4> checked_pose(std::span<const double, 16> matrix, std::string* why);

// A pose the gateway made itself (a prediction): finite, and within the 1 km a tracker may report.
bool within_room_limit(const math::Mat4& pose);

inline math::Mat4 to_room(const math::Mat4& tracker_to_room, const math::Mat4& tracker_pose) {
    return math::multiply(tracker_to_room, tracker_pose);
}

}  // namespace hrr::gateway::tracking
