#include "displaynode/gl/gl_eye_reprojection.hpp"

#include <stdexcept>
#include <vector>

namespace hrr::displaynode::gl {

void GlEyeReprojection::draw(const EyeContent& content, ReprojectionTarget& target) {
    context_.make_current();  // another context may have been made current on this thread since
    const DecodedFrame* frame = content.frame.get();
    // Each view's layer, checked before anything is drawn.
    std::vector<std::size_t> layers;
    for (const DecodedView* v : content.views) {
        if (!frame || v < frame->views.data() || v >= frame->views.data() + frame->views.size())
            throw std::invalid_argument("GL reprojection: an eye's view is not one of its frame's");
        layers.push_back(std::size_t(v - frame->views.data()));
    }
    // The GPU draws at the images' size (the node makes the spec's the same).
    protocol::ViewSpec spec = target.spec;
    spec.width = std::uint16_t(target.color.width);
    spec.height = std::uint16_t(target.color.height);
    if (target.depth.width != target.color.width || target.depth.height != target.color.height || !gpu_.begin(spec, content.background)) {
        clear_target(target, content.background);  // a target beyond the GPU's limits: the background, as for no frame
        return;
    }
    if (frame && frame != uploaded_.get() && !layers.empty()) {
        std::vector<const DecodedView*> all;
        for (const DecodedView& v : frame->views) all.push_back(&v);
        uploaded_.reset();  // until the upload is through (it may throw)
        gpu_.upload(all, pool_);
        uploaded_ = content.frame;
        ++frames_uploaded_;
    }
    for (const std::size_t layer : layers) gpu_.draw(layer, content.splat);
    if (content.local) gpu_.draw(content.local->project(target, content.head));
    gpu_.read(target.color, target.depth);
}

}  // namespace hrr::displaynode::gl
