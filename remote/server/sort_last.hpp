#pragma once
// The seeds' remote cluster in miniature (hrr-render-server --mpi): every MPI
// rank renders its share of the scene's parts, and rank 0, which serves the
// link, composites the 2.5D images sort-last by depth (direct send: each rank
// sends its colour + depth to rank 0, which keeps the nearer pixel).
//
// Only the render thread of rank 0 and the main thread of the other ranks call
// MPI, one at a time (MPI_THREAD_SERIALIZED suffices). What travels per frame
// is HRR/1's own encoding of the views, lights, variant switches and parameters.

#include <mpi.h>

#include <memory>
#include <vector>

#include "remote/server/renderer.hpp"
#include "remote/server/scene_renderer.hpp"

namespace hrr::remote {

// Which rank renders which mesh: greedy by triangle count, so shares are even.
std::vector<int> assign_meshes(const std::vector<TriangleMesh>& meshes, int ranks);

// Rank 0's Renderer: renders its own share, gathers the others', composites.
class SortLastRenderer final : public Renderer {
public:
    // `local` renders rank 0's share; `all_variants` are the whole scene's parts.
    SortLastRenderer(MPI_Comm comm, std::unique_ptr<SceneRenderer> local, SceneInfo whole_scene);
    ~SortLastRenderer() override;  // tells the other ranks to stop

    void render(const protocol::ViewSpec& view, std::int32_t timestep, const std::vector<protocol::Light>& lights,
                const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) override;
    bool set_variant_visible(const std::string& name, bool visible) override;
    void set_parameter(std::uint16_t parameter_id, const protocol::ParameterValue& value) override;
    SceneInfo scene_info() const override;
    double last_composite_ms() const override { return composite_ms_; }

private:
    MPI_Comm comm_;
    int ranks_ = 1;
    std::unique_ptr<SceneRenderer> local_;
    SceneInfo whole_;
    std::vector<std::pair<std::string, bool>> pending_variants_;
    std::vector<protocol::Parameter> pending_parameters_;
    double composite_ms_ = 0;
};

// What the whole scene looks like to a client (bounds, variants, timesteps).
SceneInfo scene_info_of(const SceneSource& scene);

// The other ranks: render on rank 0's word until it says stop. A job this
// rank cannot render is answered "failed" (rank 0 then refuses the request)
// and the rank goes on with the next.
void run_sort_last_worker(MPI_Comm comm, Renderer& local);

// Keeps the nearer of two pixels, by the view's depth convention (pure kernel).
void composite_nearer(ImageView<Rgba8> color, ImageView<float> depth, ImageView<const Rgba8> other_color,
                      ImageView<const float> other_depth, protocol::DepthConvention convention);

}  // namespace hrr::remote
