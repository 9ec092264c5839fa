#pragma once
// The reference renderer: primary-ray ray casting of triangle meshes with
// Embree, like the seeds' DisCOVERay. Tiles of 64×64 pixels are spread over a
// thread pool; Phong shading from the LIGHTS message, in room coordinates
// (by default a point light at the request's head); an optional clipping
// plane trims every ray's interval; window depth exactly as the view's projection, convention and
// depth range give it in OpenGL; background pixels get the far value exactly.

#include <embree3/rtcore.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "common/math/mat4.hpp"
#include "protocol/messages.hpp"
#include "common/mesh/triangle_mesh.hpp"

namespace hrr::remote {

struct ViewShading;  // embree_renderer.cpp
struct SurfaceHit;

struct RenderStats {
    double render_ms = 0;
    std::uint64_t rays = 0;
    std::uint64_t hits = 0;
};

class EmbreeRenderer {
public:
    // `moving_parts`: groups of mesh indices that move together (a turning wheel);
    // each becomes an instance, so moving it never rebuilds the rest of the scene.
    EmbreeRenderer(std::vector<TriangleMesh> meshes, ThreadPool& pool, std::vector<std::vector<std::size_t>> moving_parts = {});
    ~EmbreeRenderer();
    EmbreeRenderer(const EmbreeRenderer&) = delete;
    EmbreeRenderer& operator=(const EmbreeRenderer&) = delete;

    // Places moving part `part` by `transform` (affine), relative to how it was loaded.
    void set_part_transform(std::size_t part, const math::Mat4& transform);
    // False when no mesh has this name.
    bool set_visible(const std::string& mesh_name, bool visible);
    // PROTOCOL.md's `clip_plane` in model coordinates: surfaces where a·x + b·y + c·z + d > 0 are
    // removed; (0, 0, 0, 0) removes nothing. Each ray's interval is trimmed to the kept side, so no
    // sliver of a removed surface is left and what lies behind it shows.
    void set_clip_plane(const std::array<double, 4>& plane) { clip_plane_ = plane; }
    const std::vector<TriangleMesh>& meshes() const { return meshes_; }
    Bounds3 bounds() const { return bounds_; }

    // Renders one view into color and depth (view.width × view.height). `lights` are in room
    // coordinates (the space view.view maps to eye space); none: PROTOCOL.md's default light.
    // Throws std::invalid_argument when the view's matrices cannot be inverted.
    RenderStats render(const protocol::ViewSpec& view, const std::vector<protocol::Light>& lights,
                       const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth);

private:
    void commit_if_changed();
    // The pixels [x0, x1) × [y0, y1) of a view; the number that show a surface.
    std::uint64_t render_tile(const ViewShading& view, int x0, int y0, int x1, int y1, ImageView<Rgba8> color, ImageView<float> depth) const;
    // Lane i of a traced packet: its nearest surface, the normal in model space (instances report their own).
    std::optional<SurfaceHit> hit_of(const RTCRayHit16& packet, int i) const;

    // Layer 0 holds the meshes that never move; layer 1 + k is moving part k.
    struct Layer {
        RTCScene scene = nullptr;
        RTCGeometry instance = nullptr;
        std::vector<std::size_t> meshes;  // geometry ID within the layer → mesh index
        math::Mat4 normal_matrix = math::identity();  // inverse transpose of its transform
        bool dirty = true;
    };

    ThreadPool& pool_;
    std::vector<TriangleMesh> meshes_;
    std::vector<bool> visible_;
    std::vector<std::array<float, 3>> mesh_colors_;
    Bounds3 bounds_;
    RTCDevice device_ = nullptr;
    RTCScene top_ = nullptr;
    std::vector<Layer> layers_;
    std::vector<RTCGeometry> geometries_;  // by mesh index
    std::vector<std::size_t> layer_of_;    // by mesh index
    bool top_dirty_ = true;
    std::array<double, 4> clip_plane_{};
};

}  // namespace hrr::remote
