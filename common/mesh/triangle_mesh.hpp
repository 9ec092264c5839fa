#pragma once
// A named triangle mesh: what the loaders produce, what the renderer draws,
// and what a client switches on and off as a VARIANT.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hrr {

struct TriangleMesh {
    std::string name;
    std::vector<std::array<float, 3>> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
};

struct Bounds3 {
    std::array<double, 3> lo{1e300, 1e300, 1e300};
    std::array<double, 3> hi{-1e300, -1e300, -1e300};
    void extend(const std::array<float, 3>& p) {
        for (int i = 0; i < 3; ++i) {
            lo[i] = std::min(lo[i], double(p[i]));
            hi[i] = std::max(hi[i], double(p[i]));
        }
    }
    bool empty() const { return lo[0] > hi[0]; }
};

Bounds3 bounds_of(const std::vector<TriangleMesh>& meshes);

}  // namespace hrr
