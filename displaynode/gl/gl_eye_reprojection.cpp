#include "displaynode/gl/gl_eye_reprojection.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "displaynode/screen_image.hpp"

namespace hrr::displaynode::gl {

namespace {

// The context current for the scope, released at its end (a throw included).
class Current {
public:
    explicit Current(HeadlessGl& context) : context_(context) { context_.make_current(); }
    ~Current() { context_.release(); }
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;

private:
    HeadlessGl& context_;
};

bool same_frame(const std::weak_ptr<const DecodedFrame>& a, const std::shared_ptr<const DecodedFrame>& b) {
    // By owner: a weak_ptr keeps its control block, so a new frame at the old one's address is still another.
    return !a.owner_before(b) && !b.owner_before(a);
}

}  // namespace

GlEyeReprojection::GlEyeReprojection(ThreadPool& pool) : pool_(pool) {
    Current current(context_);
    renderer_ = context_.renderer();
    gpu_.emplace();
}

GlEyeReprojection::~GlEyeReprojection() {
    Current current(context_);  // the GPU's objects are deleted in their context
    gpu_.reset();
}

std::vector<std::size_t> GlEyeReprojection::indexes_of(const EyeContent& content) {
    const DecodedFrame* frame = content.frame.get();
    std::vector<std::size_t> indexes;
    for (const DecodedView* v : content.views) {
        const DecodedView* first = frame ? frame->views.data() : nullptr;
        const bool in_frame = frame && !std::less<const DecodedView*>{}(v, first) && std::less<const DecodedView*>{}(v, first + frame->views.size());
        if (!in_frame) throw std::invalid_argument("GL reprojection: an eye's view is not one of its frame's");
        indexes.push_back(std::size_t(v - first));
    }
    return indexes;
}

std::vector<std::size_t> GlEyeReprojection::layers_for(const EyeContent& content, const std::vector<std::size_t>& indexes) {
    const DecodedFrame* frame = content.frame.get();
    if (frame && !same_frame(frame_, content.frame)) {
        // As many layers as this node drew of the frame before (a `screens` node draws its own views only).
        gpu_->forget(std::max<std::size_t>(layers_given_, 1));
        frame_ = content.frame;
        layer_of_.assign(frame->views.size(), std::nullopt);
        layers_given_ = 0;
    }
    std::vector<std::size_t> layers;
    for (const std::size_t i : indexes) {
        if (!layer_of_[i]) layer_of_[i] = layers_given_++;
        layers.push_back(*layer_of_[i]);
    }
    // What this eye needs and the layers do not hold. Twice at most: an upload that had to make the arrays
    // larger (a view larger than the frame's first ones) loses the layers it did not write, and the second
    // writes those into arrays that fit every layer held (it makes them again only to grow, never to shrink).
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<GlReprojector::LayerUpload> uploads;
        for (std::size_t k = 0; k < layers.size(); ++k)
            if (!gpu_->holds(layers[k])) uploads.push_back({layers[k], &frame->views[indexes[k]]});
        if (uploads.empty()) break;
        gpu_->upload(uploads, &pool_);
        for (const auto& u : uploads) views_uploaded_ += gpu_->holds(u.layer);
    }
    return layers;
}

void GlEyeReprojection::draw(const EyeContent& content, ReprojectionTarget& target) {
    const std::vector<std::size_t> indexes = indexes_of(content);  // checked before anything is drawn
    if (target.depth.width != target.color.width || target.depth.height != target.color.height)
        throw std::invalid_argument("GL reprojection: a target's colour and depth differ in size");
    Current current(context_);
    // The GPU draws at the images' size (the node makes the spec's the same).
    protocol::ViewSpec spec = target.spec;
    spec.width = std::uint16_t(target.color.width);
    spec.height = std::uint16_t(target.color.height);
    if (target.color.width > 0xffff || target.color.height > 0xffff || !gpu_->begin(spec, content.background)) {
        // Beyond the GPU's limits: the background, as for no frame, and the local layer on the CPU.
        clear_target(target, content.background, &pool_);
        if (content.local) content.local->draw(target, content.head, pool_);
        return;
    }
    for (const std::size_t layer : layers_for(content, indexes)) gpu_->draw(layer, content.splat);
    if (content.local) gpu_->draw(content.local->project(target, content.head));
    gpu_->read(target.color, target.depth);
}

void GlEyeReprojection::draw_asis(const EyeContent& content, ImageView<Rgba8> out) {
    std::vector<std::size_t> indexes = indexes_of(content);
    indexes.resize(std::min<std::size_t>(indexes.size(), 1));  // the screen's own view
    const DecodedView* view = content.views.empty() ? nullptr : content.views.front();
    if (view && out.width <= 0xffff && out.height <= 0xffff) {
        Current current(context_);
        protocol::ViewSpec spec = view->view.spec;
        spec.width = std::uint16_t(out.width);
        spec.height = std::uint16_t(out.height);
        if (gpu_->begin(spec, content.background) && gpu_->draw_asis(layers_for(content, indexes).front(), content.background)) {
            gpu_->read(out);
            return;
        }
    }
    // No view (the background), one the GPU does not hold (no depth), or a screen beyond its limits: as the CPU does it.
    displaynode::draw_asis(view, out, content.background);
}

}  // namespace hrr::displaynode::gl
