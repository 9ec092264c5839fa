#pragma once
// display.backend `gl`: a node's eyes reprojected on the GPU (GlReprojector) in a headless context of its
// own, the local layer drawn into the same target with the same depth test, and read back into the eye's
// images, where the presenter and the status page take them as from the CPU. Each view of a frame is
// uploaded once into a layer of the GPU's texture arrays that every eye and tick draws from until the
// nodes agree on the next frame: ahead, as the frame completes on the node (prepare(), GlFrameUploader's
// thread), the views this node drew of the frame before (a node of the `screens` layout draws its own
// screens' views only); else, and for a view no eye drew before, at the first eye that draws it. The holes
// the newest frame leaves are filled from the frame before on the read-back images, by the CPU's HoleFiller
// (the frame before is not on the GPU), after the local layer where no cut is drawn. Where the GPU cannot take the target (beyond its limits), the eye is the
// background and the local layer, drawn on the CPU. `asis` is drawn on the GPU too, from the same layers. Made and used on the node's one drawing thread; the
// context is current only while an eye is drawn, so that a window's (GLX) can be between draws.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "displaynode/reproject/eye_reprojection.hpp"
#include "displaynode/reproject/gl/gl_frame_uploader.hpp"
#include "displaynode/reproject/gl/gl_reprojector.hpp"
#include "displaynode/reproject/gl/headless_gl.hpp"

namespace hrr::displaynode::gl {

class GlEyeReprojection final : public EyeReprojection {
public:
    // Throws std::runtime_error where no context can be made or a shader does not build. The copy of views
    // into the GPU's pixel buffers, and the fallback's local layer, run on the pool.
    explicit GlEyeReprojection(ThreadPool& pool);
    ~GlEyeReprojection() override;
    void draw(const EyeContent& content, ReprojectionTarget& target) override;
    void draw_asis(const EyeContent& content, ImageView<Rgba8> out) override;
    void prepare(const std::shared_ptr<const DecodedFrame>& frame) override;
    std::string renderer() const { return renderer_; }
    std::string summary() const override;
    // Views the drawing thread uploaded (those not uploaded ahead), and frames uploaded ahead.
    std::size_t views_uploaded() const { return views_uploaded_; }
    // The last draw's holes and what the frame before filled of them (on the CPU, as CpuEyeReprojection does).
    const HoleFill& last_fill() const { return last_fill_; }
    UploaderCounters uploads_ahead() const;
    bool uploads_done_within(std::chrono::milliseconds limit) const;

private:
    // Each view's index in its frame (std::invalid_argument where one is not of it).
    static std::vector<std::size_t> indexes_of(const EyeContent& content);
    // Their layers, uploaded where they are not held yet.
    std::vector<std::size_t> layers_for(const EyeContent& content, const std::vector<std::size_t>& indexes);

    ThreadPool& pool_;
    HeadlessGl context_;
    std::string renderer_;
    std::optional<GlReprojector> gpu_;  // made once the context is current
    std::optional<StagingRing> staging_;  // for the uploads of this thread
    std::optional<GlFrameUploader> uploader_;  // none where EGL gave it no context
    std::optional<std::string> uploader_failure_;
    std::unique_ptr<PreparedFrame> shown_;  // the layers drawn: the frame the nodes agreed on
    std::size_t views_uploaded_ = 0;
    HoleFiller hole_filler_;
    HoleFill last_fill_;
};

}  // namespace hrr::displaynode::gl
