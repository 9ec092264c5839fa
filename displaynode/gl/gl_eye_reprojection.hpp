#pragma once
// display.backend `gl`: a node's eyes reprojected on the GPU (GlReprojector) in a headless context of its
// own, and read back into the eye's images, where the local layer, the presenter and the status page take
// them as from the CPU. Made and used on the node's one drawing thread.

#include <string>

#include "displaynode/eye_reprojection.hpp"
#include "displaynode/gl/gl_reprojector.hpp"
#include "displaynode/gl/headless_gl.hpp"

namespace hrr::displaynode::gl {

class GlEyeReprojection final : public EyeReprojection {
public:
    GlEyeReprojection() = default;  // throws std::runtime_error where no context can be made or a shader does not build
    void draw(std::span<const DecodedView* const> views, ReprojectionTarget& target, Splat splat, Rgba8 background) override;
    std::string renderer() const { return context_.renderer(); }

private:
    HeadlessGl context_;
    GlReprojector gpu_;
};

}  // namespace hrr::displaynode::gl
