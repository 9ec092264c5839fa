#include "remote/server/scene_renderer.hpp"

#include <cmath>
#include <filesystem>
#include <mutex>

#include "common/mesh/mesh_loader.hpp"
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
    : renderer_(std::move(meshes), pool, meshes_of(parts)),
      parts_(std::move(parts)),
      timestep_count_(std::max(1u, timestep_count)),
      parameters_(scene_parameters()) {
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

void SceneRenderer::set_parameter(std::uint16_t parameter_id, const protocol::ParameterValue& value) {
    if (parameter_id >= parameters_.size()) throw std::out_of_range("no parameter " + std::to_string(parameter_id));
    protocol::ParameterInfo& info = parameters_[parameter_id];
    if (info.value == value) return;
    info.value = value;
    ++modification_count_;
    if (info.name == "clip_plane") renderer_.set_clip_plane(value);
}

std::vector<protocol::ParameterInfo> scene_parameters() {
    protocol::ParameterInfo clip;
    clip.parameter_id = 0;
    clip.parameter_count = 1;
    clip.kind = protocol::ParameterKind::plane;
    clip.name = "clip_plane";
    clip.label = "Clipping plane";
    return {clip};
}

SceneInfo SceneRenderer::scene_info() const {
    SceneInfo info = base_;
    info.parameters = parameters_;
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

SceneSource load_scene(const std::vector<std::string>& paths) {
    SceneSource scene;
    std::vector<std::string> files = paths;
    const std::string motorbike = "/usr/share/doc/openfoam-examples/examples/resources/geometry/motorBike.obj.gz";
    if (files.empty() && std::filesystem::exists(motorbike)) files.push_back(motorbike);
    for (const auto& f : files) {
        auto loaded = load_meshes(f);
        for (auto& m : loaded) scene.meshes.push_back(std::move(m));
    }
    std::size_t triangles = 0;
    if (scene.meshes.empty()) {
        scene.meshes = turbine_scene();
        for (const auto& m : scene.meshes) triangles += m.triangles.size();
        scene.description = "built-in turbine (" + std::to_string(triangles) + " triangles, blades turning)";
        scene.parts = {TurningPart{{2}, {0, 0, 0}, {0, 0, 1}, 10}};
        scene.timestep_count = 36;
        return scene;
    }
    for (const auto& m : scene.meshes) triangles += m.triangles.size();
    scene.parts = wheels_of(scene.meshes);
    scene.timestep_count = scene.parts.empty() ? 1 : 36;
    scene.description = std::to_string(files.size()) + " file(s), " + std::to_string(scene.meshes.size()) + " parts, " +
                        std::to_string(triangles) + " triangles" + (scene.parts.empty() ? "" : ", wheels turning");
    return scene;
}

SceneSource share_of(const SceneSource& scene, const std::vector<int>& owner, int rank) {
    SceneSource share;
    share.timestep_count = scene.timestep_count;
    share.description = scene.description;
    std::vector<std::size_t> new_index(scene.meshes.size(), SIZE_MAX);
    for (std::size_t i = 0; i < scene.meshes.size(); ++i)
        if (owner[i] == rank) {
            new_index[i] = share.meshes.size();
            share.meshes.push_back(scene.meshes[i]);
        }
    for (const TurningPart& part : scene.parts) {
        TurningPart mine = part;
        mine.meshes.clear();
        for (std::size_t m : part.meshes)
            if (new_index[m] != SIZE_MAX) mine.meshes.push_back(new_index[m]);
        if (!mine.meshes.empty()) share.parts.push_back(mine);
    }
    return share;
}

std::unique_ptr<SceneRenderer> make_renderer(SceneSource scene, ThreadPool& pool) {
    return std::make_unique<SceneRenderer>(std::move(scene.meshes), std::move(scene.parts), scene.timestep_count, pool);
}

std::unique_ptr<SceneRenderer> make_scene(const std::vector<std::string>& paths, ThreadPool& pool, std::string* description) {
    SceneSource scene = load_scene(paths);
    if (description) *description = scene.description;
    return make_renderer(std::move(scene), pool);
}

}  // namespace hrr::remote
