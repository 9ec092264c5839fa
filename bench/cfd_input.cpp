#include "bench/cfd_input.hpp"

#include <cmath>

#include "common/concurrency/thread_pool.hpp"
#include "common/math/camera.hpp"
#include "remote/render/embree_renderer.hpp"
#include "remote/scene/mesh_loader.hpp"

namespace hrr::bench {

std::filesystem::path default_cfd_mesh() {
    return "/usr/share/doc/openfoam-examples/examples/resources/geometry/motorBike.obj.gz";
}

std::optional<BenchInput> cfd_input(const std::filesystem::path& mesh, int size) {
    if (!std::filesystem::exists(mesh)) return std::nullopt;
    ThreadPool pool(0);
    auto meshes = remote::load_meshes(mesh);
    std::size_t triangles = 0;
    for (const auto& m : meshes) triangles += m.triangles.size();
    remote::EmbreeRenderer renderer(std::move(meshes), pool);
    const auto b = renderer.bounds();
    const math::Vec3 centre{(b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, (b.lo[2] + b.hi[2]) / 2};
    const double radius = 0.5 * std::sqrt(std::pow(b.hi[0] - b.lo[0], 2) + std::pow(b.hi[1] - b.lo[1], 2) + std::pow(b.hi[2] - b.lo[2], 2));
    // Three-quarter view from the front left, slightly above, as an engineer would first look at it.
    const math::Vec3 eye{centre[0] - 1.6 * radius, centre[1] - 1.3 * radius, centre[2] + 0.7 * radius};
    protocol::ViewSpec view;
    view.width = view.height = static_cast<std::uint16_t>(size);
    view.view = math::look_at(eye, centre, {0, 0, 1});
    view.projection = math::perspective(40.0, 1.0, 0.01 * radius, 100.0 * radius);
    BenchInput in{"motorbike",
                  "OpenFOAM motorBike.obj (" + std::to_string(triangles) + " triangles) ray-cast by EmbreeRenderer, near/far 1e4",
                  Image<Rgba8>(size, size), Image<float>(size, size)};
    renderer.render(view, {}, {0.1f, 0.1f, 0.15f, 1.0f}, in.color.view(), in.depth.view());
    return in;
}

}  // namespace hrr::bench
