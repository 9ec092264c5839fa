#pragma once
// display.backend `gl`: a node's eyes reprojected on the GPU (GlReprojector) in a headless context of its
// own, the local layer drawn into the same target with the same depth test, and read back into the eye's
// images, where the presenter and the status page take them as from the CPU. Each view of a frame is
// uploaded once, at the first eye that draws it (a node of the `screens` layout uploads its own screens'
// views only), into a layer of the GPU's texture arrays that every later eye and tick draws from until the
// nodes agree on the next frame. Where the GPU cannot take the target (beyond its limits), the eye is the
// background and the local layer, drawn on the CPU. `asis` is drawn on the GPU too, from the same layers. Made and used on the node's one drawing thread; the
// context is current only while an eye is drawn, so that a window's (GLX) can be between draws.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "displaynode/eye_reprojection.hpp"
#include "displaynode/gl/gl_reprojector.hpp"
#include "displaynode/gl/headless_gl.hpp"

namespace hrr::displaynode::gl {

class GlEyeReprojection final : public EyeReprojection {
public:
    // Throws std::runtime_error where no context can be made or a shader does not build. The copy of views
    // into the GPU's pixel buffers, and the fallback's local layer, run on the pool.
    explicit GlEyeReprojection(ThreadPool& pool);
    ~GlEyeReprojection() override;
    void draw(const EyeContent& content, ReprojectionTarget& target) override;
    void draw_asis(const EyeContent& content, ImageView<Rgba8> out) override;
    std::string renderer() const { return renderer_; }
    std::size_t views_uploaded() const { return views_uploaded_; }

private:
    // Each view's index in its frame (std::invalid_argument where one is not of it).
    static std::vector<std::size_t> indexes_of(const EyeContent& content);
    // Their layers, uploaded where they are not held yet.
    std::vector<std::size_t> layers_for(const EyeContent& content, const std::vector<std::size_t>& indexes);

    ThreadPool& pool_;
    HeadlessGl context_;
    std::string renderer_;
    std::optional<GlReprojector> gpu_;  // made once the context is current
    // The frame whose views the layers hold, without keeping its images alive; and each of its views' layer,
    // given in the order the eyes first draw them.
    std::weak_ptr<const DecodedFrame> frame_;
    std::vector<std::optional<std::size_t>> layer_of_;
    std::size_t layers_given_ = 0;
    std::size_t views_uploaded_ = 0;
};

}  // namespace hrr::displaynode::gl
