#pragma once
// The embedded default scene, so the server always starts: a small turbine
// (casing, hub, five blades) whose blades turn with the timestep.

#include <vector>

#include "common/mesh/triangle_mesh.hpp"

namespace hrr::remote {

std::vector<TriangleMesh> turbine_scene();

}  // namespace hrr::remote
