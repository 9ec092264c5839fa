#include "remote/server/scene_renderer.hpp"

#include <cmath>
#include <filesystem>
#include <mutex>

#include "remote/scene/mesh_loader.hpp"
#include "remote/scene/procedural_scene.hpp"

namespace hrr::remote {

namespace {
std::vector<std::vector<std::size_t>> meshes_of(const std::vector<TurningPart>& parts) {
    std::vector<std::vector<std::size_t>> out;
    for (const auto& p : parts) out.push_back(p.meshes);
    return out;
}
}  // namespace

SceneRenderer::SceneRenderer(std::vector<TriangleMesh> meshes, std::vector<TurningPart> parts, std::uint32_t timestep_count,
                             ThreadPool& pool)
    : renderer_(std::move(meshes), pool, meshes_of(parts)), parts_(std::move(parts)), timestep_count_(std::max(1u, timestep_count)) {
    for (const auto& m : renderer_.meshes())
        if (std::none_of(variants_.begin(), variants_.end(), [&](const auto& v) { return v.first == m.name; }))
            variants_.emplace_back(m.name, true);
    const auto b = renderer_.bounds();
    base_.center = {(b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, (b.lo[2] + b.hi[2]) / 2};
    base_.radius = b.empty() ? 0.0
                             : 0.5 * std::sqrt(std::pow(b.hi[0] - b.lo[0], 2) + std::pow(b.hi[1] - b.lo[1], 2) + std::pow(b.hi[2] - b.lo[2], 2));
}

void SceneRenderer::render(const protocol::ViewSpec& view, std::int32_t timestep, const std::vector<protocol::Light>& lights,
                           const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) {
    const std::int32_t step = std::clamp<std::int32_t>(timestep, 0, std::int32_t(timestep_count_) - 1);
    if (step != placed_timestep_) {
        for (std::size_t p = 0; p < parts_.size(); ++p)
            renderer_.set_part_transform(p, math::rotation_about(parts_[p].centre, parts_[p].axis, parts_[p].degrees_per_timestep * step));
        placed_timestep_ = step;
    }
    renderer_.render(view, lights, background, color, depth);
}

bool SceneRenderer::set_variant_visible(const std::string& name, bool visible) {
    if (!renderer_.set_visible(name, visible)) return false;
    for (auto& v : variants_)
        if (v.first == name && v.second != visible) {
            v.second = visible;
            ++modification_count_;
        }
    return true;
}

SceneInfo SceneRenderer::scene_info() const {
    SceneInfo info = base_;
    info.timestep_count = timestep_count_;
    info.variants = variants_;
    info.modification_count = modification_count_;
    return info;
}

namespace {

std::array<double, 3> centre_of(const std::vector<TriangleMesh>& meshes, const std::vector<std::size_t>& which) {
    Bounds3 b;
    for (std::size_t i : which)
        for (const auto& v : meshes[i].vertices) b.extend(v);
    return {(b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, (b.lo[2] + b.hi[2]) / 2};
}

// The motorbike's wheels (groups fr-wh-*, rr-wh-*) turn about the lateral axis.
std::vector<TurningPart> wheels_of(const std::vector<TriangleMesh>& meshes) {
    std::vector<TurningPart> parts;
    for (const char* prefix : {"fr-wh", "rr-wh"}) {
        TurningPart p;
        for (std::size_t i = 0; i < meshes.size(); ++i)
            if (meshes[i].name.rfind(prefix, 0) == 0) p.meshes.push_back(i);
        if (p.meshes.empty()) continue;
        p.centre = centre_of(meshes, p.meshes);
        p.axis = {0, 1, 0};
        p.degrees_per_timestep = -10;
        parts.push_back(p);
    }
    return parts;
}

}  // namespace

std::unique_ptr<SceneRenderer> make_scene(const std::vector<std::string>& paths, ThreadPool& pool, std::string* description) {
    std::vector<TriangleMesh> meshes;
    std::vector<std::string> files = paths;
    const std::string motorbike = "/usr/share/doc/openfoam-examples/examples/resources/geometry/motorBike.obj.gz";
    if (files.empty() && std::filesystem::exists(motorbike)) files.push_back(motorbike);
    for (const auto& f : files) {
        auto loaded = load_meshes(f);
        for (auto& m : loaded) meshes.push_back(std::move(m));
    }
    std::size_t triangles = 0;
    if (meshes.empty()) {
        meshes = turbine_scene();
        for (const auto& m : meshes) triangles += m.triangles.size();
        if (description) *description = "built-in turbine (" + std::to_string(triangles) + " triangles, blades turning)";
        TurningPart blades{{2}, {0, 0, 0}, {0, 0, 1}, 10};
        return std::make_unique<SceneRenderer>(std::move(meshes), std::vector<TurningPart>{blades}, 36, pool);
    }
    for (const auto& m : meshes) triangles += m.triangles.size();
    auto parts = wheels_of(meshes);
    if (description) {
        *description = std::to_string(files.size()) + " file(s), " + std::to_string(meshes.size()) + " parts, " +
                       std::to_string(triangles) + " triangles" + (parts.empty() ? "" : ", wheels turning");
    }
    const std::uint32_t steps = parts.empty() ? 1 : 36;
    return std::make_unique<SceneRenderer>(std::move(meshes), std::move(parts), steps, pool);
}

}  // namespace hrr::remote
