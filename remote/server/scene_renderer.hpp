#pragma once
// Renderer (remote/server/renderer.hpp) over the Embree ray caster: meshes as
// variants, parts that turn about an axis as the timestep advances, and the
// parameters it offers (scene_parameters()).

#include <memory>
#include <vector>

#include "common/math/camera.hpp"
#include "remote/render/embree_renderer.hpp"
#include "remote/server/renderer.hpp"

namespace hrr::remote {

struct TurningPart {
    std::vector<std::size_t> meshes;
    math::Vec3 centre{};
    math::Vec3 axis{0, 0, 1};
    double degrees_per_timestep = 10;
};

class SceneRenderer final : public Renderer {
public:
    SceneRenderer(std::vector<TriangleMesh> meshes, std::vector<TurningPart> parts, std::uint32_t timestep_count, ThreadPool& pool);

    void render(const protocol::ViewSpec& view, std::int32_t timestep, const std::vector<protocol::Light>& lights,
                const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) override;
    bool set_variant_visible(const std::string& name, bool visible) override;
    void set_parameter(std::uint16_t parameter_id, const protocol::ParameterValue& value) override;
    SceneInfo scene_info() const override;

private:
    EmbreeRenderer renderer_;
    std::vector<TurningPart> parts_;
    std::uint32_t timestep_count_;
    std::int32_t placed_timestep_ = -1;
    std::vector<std::pair<std::string, bool>> variants_;
    std::uint32_t modification_count_ = 0;
    std::vector<protocol::ParameterInfo> parameters_;
    SceneInfo base_;
};

// What every scene of the reference server offers: `clip_plane` (id 0, kind plane, no plane at first).
std::vector<protocol::ParameterInfo> scene_parameters();

// A scene before it is handed to a renderer: its meshes, the parts that turn, its timesteps.
struct SceneSource {
    std::vector<TriangleMesh> meshes;
    std::vector<TurningPart> parts;
    std::uint32_t timestep_count = 1;
    std::string description;
};

// The default scene, in this order: the meshes given, else the OpenFOAM
// motorbike if installed (its wheels turn), else the procedural turbine.
SceneSource load_scene(const std::vector<std::string>& paths);
// The meshes whose owner is `rank`, with the turning parts renumbered to match.
SceneSource share_of(const SceneSource& scene, const std::vector<int>& owner, int rank);
std::unique_ptr<SceneRenderer> make_renderer(SceneSource scene, ThreadPool& pool);
std::unique_ptr<SceneRenderer> make_scene(const std::vector<std::string>& paths, ThreadPool& pool, std::string* description);

}  // namespace hrr::remote
