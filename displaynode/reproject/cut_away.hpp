#pragma once
// The remote's clipping plane on the node (CONFIG.md §4a cut, issue 27): while the remote has not yet
// rendered a new plane, the reprojected points on the side it removes are hidden at once, so a cut
// answers at the local rate. A pass over a reprojected target before the local layer: a pixel whose
// surface lies where a·x + b·y + c·z + d > 0 in the room becomes background at the far depth.

#include <array>

#include "common/concurrency/thread_pool.hpp"
#include "displaynode/reproject/reprojection.hpp"

namespace hrr::displaynode {

using RoomPlane = std::array<double, 4>;  // all 0: no plane

// Pixels hidden. The plane is taken into the target's clip space once (a plane is a row vector:
// p_clip = p_room · (P·V)⁻¹), so each pixel costs a dot product with its NDC point.
std::uint64_t hide_cut_away(ReprojectionTarget& target, const RoomPlane& plane, Rgba8 background, ThreadPool* pool = nullptr);

}  // namespace hrr::displaynode
