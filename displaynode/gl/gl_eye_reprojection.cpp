#include "displaynode/gl/gl_eye_reprojection.hpp"

namespace hrr::displaynode::gl {

void GlEyeReprojection::draw(std::span<const DecodedView* const> views, ReprojectionTarget& target, Splat splat, Rgba8 background) {
    if (target.color.width != target.spec.width || target.color.height != target.spec.height || !gpu_.begin(target.spec, background)) {
        clear_target(target, background);  // nothing the GPU can draw: what the CPU would show, the background
        return;
    }
    for (const DecodedView* v : views) gpu_.draw(*v, splat);
    gpu_.read(target.color, target.depth);
}

}  // namespace hrr::displaynode::gl
