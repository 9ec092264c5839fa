#pragma once
// Real CFD depth maps for the benchmarks: a mesh from Debian's
// openfoam-examples ray-cast by our own Embree renderer, as a render server
// would send it (perspective depth, background exactly far).

#include <filesystem>
#include <memory>

#include "bench/bench_inputs.hpp"

namespace hrr::bench {

std::filesystem::path default_cfd_mesh();  // the OpenFOAM motorbike, where the package is installed

// Where a camera stands, in units of the mesh's bounding radius from its centre.
struct CfdCamera {
    std::string name;
    std::string description;
    std::array<double, 3> eye;     // eye = centre + radius · eye
    std::array<double, 3> target;  // looks at centre + radius · target
    double fovy_degrees;
};
// The three-quarter overview from the front left (about two thirds background).
CfdCamera overview_camera();
// A close-up of the engine and front wheel that fills the frame with geometry (under 5 % background).
CfdCamera closeup_camera();

class CfdScene {
public:
    // nullptr when the file does not exist; throws when it exists but cannot be loaded.
    static std::unique_ptr<CfdScene> load(const std::filesystem::path& mesh);
    ~CfdScene();

    // near = far / far_over_near; far stays just beyond the whole mesh, as a
    // careful application sets it, so a larger ratio means a nearer near plane.
    // Standard: NDC z ∈ [−1, 1], d = z/2 + 1/2; reversed: NDC z ∈ [0, 1], near → 1.
    BenchInput render(const CfdCamera& camera, int size, protocol::DepthConvention convention, double far_over_near) const;
    // As the benchmark's main inputs: standard depth, near 0.01 and far 100 radii.
    BenchInput render(const CfdCamera& camera, int size) const;

    // The camera's ViewSpec (the matrices a reprojection needs), and a render of any ViewSpec: the
    // ground truth a reprojected image is judged against.
    protocol::ViewSpec view_of(const CfdCamera& camera, int size, protocol::DepthConvention convention, double far_over_near) const;
    void render(const protocol::ViewSpec& view, ImageView<Rgba8> color, ImageView<float> depth) const;

private:
    struct Impl;
    explicit CfdScene(std::unique_ptr<Impl> impl);
    BenchInput render(const CfdCamera& camera, int size, protocol::DepthConvention convention, double near, double far) const;
    std::unique_ptr<Impl> impl_;
};

}  // namespace hrr::bench
