#pragma once
// Where a node's eye gets the remote's views drawn (DESIGN.md: the agent): by the CPU reference
// (Reprojector, on the node's pool; display.backend `offscreen`) or by the GPU (gl/gl_eye_reprojection.hpp;
// `gl`). Either way the eye's colour and depth end up in the target's images, the local layer
// depth-composited with them, for the presenter and the status page.

#include <memory>
#include <span>
#include <string>

#include "common/concurrency/thread_pool.hpp"
#include "common/math/mat4.hpp"
#include "displaynode/store/frame_store.hpp"
#include "displaynode/reproject/hole_fill.hpp"
#include "displaynode/reproject/local_layer.hpp"
#include "displaynode/reproject/reprojection.hpp"

namespace hrr::displaynode {

// What an eye shows.
struct EyeContent {
    // The frame the nodes agreed on (null before the first): held, so that a backend may keep what it made of
    // it (the GPU's textures) for the frame's other eyes and ticks.
    std::shared_ptr<const DecodedFrame> frame;
    std::span<const DecodedView* const> views;  // of the frame's views, those this eye draws
    Splat splat = Splat::adaptive;
    Rgba8 background{0, 0, 0, 255};
    LocalLayer* local = nullptr;  // drawn after the views, the nearer of remote and local winning at each pixel
    // The remote's clipping plane as the gateway wants it now, in the room (all 0: none): what it cuts
    // away is hidden before the local layer is drawn (cut_away.hpp), ahead of the remote's next frame.
    std::array<double, 4> clip_plane{};
    std::optional<math::Mat4> wand{};  // the wand's pointer in the room while it is tracked: the local layer draws its ray
    // Of the frame agreed on before it, the same views: where `views` leave holes, what these show there
    // (hole_fill.hpp), on the CPU in either backend.
    std::span<const DecodedView* const> older{};
};

class EyeReprojection {
public:
    virtual ~EyeReprojection() = default;
    // The target cleared to the background and the far depth, every view drawn into it, the holes they leave
    // filled from the older views (the CPU's), then the local layer.
    // The views must be of content.frame's (std::invalid_argument where the GPU's are not).
    virtual void draw(const EyeContent& content, ReprojectionTarget& target) = 0;
    // `asis`: the first of content.views (a screen's own) as it came, scaled to `out`, display.background
    // where it has no surface (screen_drawing.hpp's draw_asis, which the CPU's is); the background where there is
    // no view. The local layer is not drawn.
    virtual void draw_asis(const EyeContent& content, ImageView<Rgba8> out) = 0;
    // A frame complete on this node, which the nodes may agree on next: a backend may make ready what it
    // will draw of it (the GPU uploads it, off the frame loop). Never waits for that work.
    virtual void prepare(const std::shared_ptr<const DecodedFrame>& /*frame*/) {}
    // What it did, for the node's log when it stops (empty where there is nothing to say).
    virtual std::string summary() const { return {}; }
};

class CpuEyeReprojection final : public EyeReprojection {
public:
    explicit CpuEyeReprojection(ThreadPool& pool) : pool_(pool), reprojector_(pool), hole_filler_(pool) {}
    void draw(const EyeContent& content, ReprojectionTarget& target) override;
    void draw_asis(const EyeContent& content, ImageView<Rgba8> out) override;
    // The last draw's holes and what the older views filled of them.
    const HoleFill& last_fill() const { return last_fill_; }

private:
    ThreadPool& pool_;
    Reprojector reprojector_;
    HoleFiller hole_filler_;
    HoleFill last_fill_;
};

}  // namespace hrr::displaynode
