#pragma once
// A real CFD depth map for the benchmarks: a mesh from Debian's
// openfoam-examples ray-cast by our own Embree renderer, as a render server
// would send it (perspective depth, background exactly far).

#include <filesystem>
#include <optional>

#include "bench/bench_inputs.hpp"

namespace hrr::bench {

std::filesystem::path default_cfd_mesh();  // the OpenFOAM motorbike, where the package is installed

// nullopt when the file does not exist; throws when it exists but cannot be loaded.
std::optional<BenchInput> cfd_input(const std::filesystem::path& mesh, int size);

}  // namespace hrr::bench
