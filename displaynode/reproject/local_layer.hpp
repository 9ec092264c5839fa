#pragma once
// The node's own content, the compositor's local layer (DESIGN.md): the
// `local_content` meshes of the config, placed in the room by their to_room,
// and the wand's ray (the menu is drawn over all, at the screen's resolution:
// displaynode/menu/). It is
// drawn into a screen's target after the remote's reprojection, with the same
// depth test, so at every pixel the nearer of remote and local wins (001_…
// Fig. 2), both compared in the screen's own window depth: one projection, one
// convention, float depth (reversed by default: the precision the reprojection
// tests measure). Triangles are clipped to the near and far planes and to a
// guard band of twice the view around it, so what is behind the viewer is left
// out and nothing near the eye's plane blows up. Shading: the base colour lit
// from the eye (two-sided), so shapes read without a light in the config.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/config/cluster_config.hpp"
#include "common/math/mat4.hpp"
#include "displaynode/reproject/reprojection.hpp"

namespace hrr::displaynode {

class LocalLayer {
public:
    struct Part {
        std::vector<std::array<double, 3>> vertices;  // room coordinates, metres
        std::vector<std::array<std::uint32_t, 3>> triangles;
        Rgba8 color;
    };

    // The config's local content, loaded, and its display.wand_ray. A mesh that does not load is left out,
    // its reason in `errors` (the file and line): the screens still show the remote and the rest.
    static LocalLayer from_config(const config::ClusterConfig& config, std::vector<std::string>* errors = nullptr);
    LocalLayer() = default;
    explicit LocalLayer(std::vector<Part> parts, bool wand_ray = false) : parts_(std::move(parts)), wand_ray_(wand_ray) {}

    // Nothing to draw at a tick whose wand is `wand` (nullopt: untracked).
    bool empty(const std::optional<math::Mat4>& wand = std::nullopt) const { return parts_.empty() && !(wand_ray_ && wand); }
    std::size_t triangle_count() const;

    // A triangle as the target sees it, clipped and lit: corners in its pixels (rows top first) and window
    // depth, one colour.
    struct Triangle {
        std::array<float, 3> x, y, depth;
        Rgba8 color;
        float top, bottom;  // rows it spans
    };
    // Every part's triangles, for the target's spec and size (the
    // screen's projection and view for this eye). Valid until the next call; empty where the target's
    // matrices are singular or not finite.
    // `wand`: the wand's pointer in the room while it is tracked, its ray drawn with display.wand_ray.
    const std::vector<Triangle>& project(const ReprojectionTarget& target, const std::optional<math::Mat4>& wand = std::nullopt);
    // The same triangles into the target, depth-tested against what is there.
    void draw(ReprojectionTarget& target, ThreadPool& pool, const std::optional<math::Mat4>& wand = std::nullopt);

    // The wand's ray: a square beam 6 mm across from the tip 1.5 m along its −z, and an 18 mm marker at its end.
    static std::vector<Part> wand_ray_parts(const math::Mat4& pointer_to_room);

private:
    void project(const Part& part, const ReprojectionTarget& target, const math::Mat4& pvm, const std::array<double, 3>& eye);

    std::vector<Part> parts_;
    bool wand_ray_ = false;
    std::vector<Triangle> projected_;  // this draw's triangles, kept for the next
};

}  // namespace hrr::displaynode
