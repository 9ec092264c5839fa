#include "displaynode/gl/gl_eye_reprojection.hpp"

namespace hrr::displaynode::gl {

void GlEyeReprojection::draw(std::span<const DecodedView* const> views, ReprojectionTarget& target, Splat splat, Rgba8 background) {
    context_.make_current();  // another context may have been made current on this thread since
    // The GPU draws at the images' size (the node makes the spec's the same).
    protocol::ViewSpec spec = target.spec;
    spec.width = std::uint16_t(target.color.width);
    spec.height = std::uint16_t(target.color.height);
    if (target.depth.width != target.color.width || target.depth.height != target.color.height || !gpu_.begin(spec, background)) {
        clear_target(target, background);  // a target beyond the GPU's limits: the background, as for no frame
        return;
    }
    for (const DecodedView* v : views) gpu_.draw(*v, splat);
    gpu_.read(target.color, target.depth);
}

}  // namespace hrr::displaynode::gl
