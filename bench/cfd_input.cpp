#include "bench/cfd_input.hpp"

#include <cmath>
#include <cstdio>

#include "common/concurrency/thread_pool.hpp"
#include "common/math/camera.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "remote/render/embree_renderer.hpp"
#include "common/mesh/mesh_loader.hpp"

namespace hrr::bench {

std::filesystem::path default_cfd_mesh() {
    return "/usr/share/doc/openfoam-examples/examples/resources/geometry/motorBike.obj.gz";
}

CfdCamera overview_camera() {
    return {"motorbike", "three-quarter view from the front left", {-1.6, -1.3, 0.7}, {0, 0, 0}, 40.0};
}

CfdCamera closeup_camera() {
    return {"motorbike-closeup", "close-up of the rider's hand and the fairing, the frame full of geometry", {-0.5, -0.45, 0.15},
            {0.05, 0.05, -0.05}, 40.0};
}

struct CfdScene::Impl {
    ThreadPool pool{0};
    std::size_t triangles = 0;
    std::unique_ptr<remote::EmbreeRenderer> renderer;
    math::Vec3 centre{};
    double radius = 1;
};

CfdScene::CfdScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CfdScene::~CfdScene() = default;

std::unique_ptr<CfdScene> CfdScene::load(const std::filesystem::path& mesh) {
    if (!std::filesystem::exists(mesh)) return nullptr;
    auto impl = std::make_unique<Impl>();
    auto meshes = load_meshes(mesh);
    for (const auto& m : meshes) impl->triangles += m.triangles.size();
    impl->renderer = std::make_unique<remote::EmbreeRenderer>(std::move(meshes), impl->pool);
    const auto b = impl->renderer->bounds();
    impl->centre = {(b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, (b.lo[2] + b.hi[2]) / 2};
    impl->radius = 0.5 * std::sqrt(std::pow(b.hi[0] - b.lo[0], 2) + std::pow(b.hi[1] - b.lo[1], 2) + std::pow(b.hi[2] - b.lo[2], 2));
    return std::unique_ptr<CfdScene>(new CfdScene(std::move(impl)));
}

namespace {
protocol::ViewSpec camera_view(const math::Vec3& centre, double radius, const CfdCamera& camera, int size, protocol::DepthConvention convention,
                               double near, double far) {
    auto place = [&](const std::array<double, 3>& offset) {
        return math::Vec3{centre[0] + radius * offset[0], centre[1] + radius * offset[1], centre[2] + radius * offset[2]};
    };
    protocol::ViewSpec view;
    view.width = view.height = static_cast<std::uint16_t>(size);
    view.view = math::look_at(place(camera.eye), place(camera.target), {0, 0, 1});
    view.projection = math::perspective(camera.fovy_degrees, 1.0, near, far);
    view.depth_convention = convention;
    if (convention == protocol::DepthConvention::reversed) {
        view.projection = math::reversed_depth(view.projection);
        view.depth_range = protocol::DepthRange::zero_to_one;
    }
    return view;
}
}  // namespace

protocol::ViewSpec CfdScene::view_of(const CfdCamera& camera, int size, protocol::DepthConvention convention, double far_over_near) const {
    const double far = 4.0 * impl_->radius;
    return camera_view(impl_->centre, impl_->radius, camera, size, convention, far / far_over_near, far);
}

void CfdScene::render(const protocol::ViewSpec& view, ImageView<Rgba8> color, ImageView<float> depth) const {
    impl_->renderer->render(view, {}, {0.1f, 0.1f, 0.15f, 1.0f}, color, depth);
}

BenchInput CfdScene::render(const CfdCamera& camera, int size, protocol::DepthConvention convention, double near, double far) const {
    const Impl& s = *impl_;
    const protocol::ViewSpec view = camera_view(s.centre, s.radius, camera, size, convention, near, far);
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.0e", far / near);
    BenchInput in{camera.name,
                  "OpenFOAM motorBike.obj (" + std::to_string(s.triangles) + " triangles) ray-cast by EmbreeRenderer, " + camera.description +
                      ", far/near " + ratio,
                  Image<Rgba8>(size, size), Image<float>(size, size), convention};
    in.near = near;
    in.far = far;
    s.renderer->render(view, {}, {0.1f, 0.1f, 0.15f, 1.0f}, in.color.view(), in.depth.view());
    std::size_t background = 0;
    for (std::size_t i = 0; i < in.depth.size(); ++i) background += in.depth.data()[i] == protocol::codec::far_depth(convention);
    in.background_share = double(background) / double(in.depth.size());
    char share[48];
    std::snprintf(share, sizeof share, ", %.1f %% background", 100.0 * in.background_share);
    in.description += share;
    return in;
}

BenchInput CfdScene::render(const CfdCamera& camera, int size, protocol::DepthConvention convention, double far_over_near) const {
    // The farthest point of the mesh from any camera here is under 3.2 radii away.
    const double far = 4.0 * impl_->radius;
    return render(camera, size, convention, far / far_over_near, far);
}

BenchInput CfdScene::render(const CfdCamera& camera, int size) const {
    return render(camera, size, protocol::DepthConvention::standard, 0.01 * impl_->radius, 100.0 * impl_->radius);
}

}  // namespace hrr::bench
