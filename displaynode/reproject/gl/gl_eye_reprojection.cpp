#include "displaynode/reproject/gl/gl_eye_reprojection.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "displaynode/reproject/cut_away.hpp"
#include "displaynode/reproject/screen_drawing.hpp"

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

}  // namespace

GlEyeReprojection::GlEyeReprojection(ThreadPool& pool) : pool_(pool), hole_filler_(pool) {
    Current current(context_);
    renderer_ = context_.renderer();
    gpu_.emplace();
    staging_.emplace();
    try {
        uploader_.emplace(context_);
    } catch (const std::exception& e) {
        uploader_failure_ = e.what();  // every frame uploaded at the eye, as the summary says
    }
}

GlEyeReprojection::~GlEyeReprojection() {
    Current current(context_);  // the GPU's objects are deleted in their context (or one sharing them)
    shown_.reset();
    uploader_.reset();
    staging_.reset();
    gpu_.reset();
}

std::string GlEyeReprojection::summary() const {
    const UploaderCounters c = uploads_ahead();
    std::string text = "GPU uploads: " + std::to_string(c.uploaded) + " frame(s) uploaded ahead (" + std::to_string(c.taken) + " drawn, " +
                       std::to_string(c.replaced) + " replaced by a newer before their upload, " + std::to_string(c.failed) + " failed), " +
                       std::to_string(views_uploaded_) + " view(s) uploaded at the eye";
    const auto failure = uploader_ ? uploader_->failure() : uploader_failure_;
    if (failure) text += "; no uploads ahead after: " + *failure;
    return text;
}

UploaderCounters GlEyeReprojection::uploads_ahead() const { return uploader_ ? uploader_->counters() : UploaderCounters{}; }

bool GlEyeReprojection::uploads_done_within(std::chrono::milliseconds limit) const { return !uploader_ || uploader_->wait_idle(limit); }

void GlEyeReprojection::prepare(const std::shared_ptr<const DecodedFrame>& frame) {
    if (!uploader_ || !frame || !shown_ || shown_->is(frame)) return;
    // The views this node drew of the frame shown, in the order of their layers (each has one: layer() gives
    // them in turn).
    std::vector<std::size_t> views(shown_->layers_given, 0);
    for (std::size_t i = 0; i < shown_->layer_of.size(); ++i)
        if (const auto& layer = shown_->layer_of[i]) views[*layer] = i;
    // Room for two more, for faces a turning head brings in, so that they do not make the arrays again.
    const std::size_t room = std::min(frame->views.size(), views.size() + 2);
    uploader_->prepare(frame, std::move(views), room);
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
    if (!frame) return {};
    if (!shown_ || !shown_->is(content.frame)) {
        std::unique_ptr<PreparedFrame> next = uploader_ ? uploader_->take(content.frame) : nullptr;
        if (next) {
            next->layers->take_over();  // this context's GPU waits for the upload thread's transfer
        } else {
            if (uploader_) next = uploader_->take_free();
            if (!next) next = std::make_unique<PreparedFrame>();
            if (!next->layers) next->layers = std::make_unique<GlViewLayers>();
            next->layers->take_over();  // the upload thread may have written into it last
            // As many layers as this node drew of the frame before (a `screens` node draws its own views only).
            next->layers->forget(std::max<std::size_t>(shown_ ? shown_->layers_given : 0, 1));
            next->frame = content.frame;
            next->layer_of.assign(frame->views.size(), std::nullopt);
            next->layers_given = 0;
        }
        if (uploader_) uploader_->give_back(std::move(shown_));
        shown_ = std::move(next);
    }
    std::vector<std::size_t> layers;
    for (const std::size_t i : indexes) layers.push_back(shown_->layer(i));
    // What this eye needs and the layers do not hold. Twice at most: an upload that had to make the arrays
    // larger (a view larger than the frame's first ones) loses the layers it did not write, and the second
    // writes those into arrays that fit every layer held (it makes them again only to grow, never to shrink).
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<GlReprojector::LayerUpload> uploads;
        for (std::size_t k = 0; k < layers.size(); ++k)
            if (!shown_->layers->holds(layers[k])) uploads.push_back({layers[k], &frame->views[indexes[k]]});
        if (uploads.empty()) break;
        shown_->layers->upload(uploads, *staging_, &pool_);
        for (const auto& u : uploads) views_uploaded_ += shown_->layers->holds(u.layer);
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
        if (content.local) content.local->draw(target, pool_, content.wand);
        return;
    }
    for (const std::size_t layer : layers_for(content, indexes)) gpu_->draw(*shown_->layers, layer, content.splat);
    const bool cut = content.clip_plane != RoomPlane{};
    if (!cut) {
        // The holes the newest frame leaves are filled from the frame before on the read-back images, by the
        // CPU's HoleFiller (only the older views' part near the holes), after the local layer: a hole where local
        // content is drawn is no hole, so there the local content wins even where the frame before has a nearer
        // surface (the CPU backend draws the local layer after the fill). The GPU keeps the local layer.
        if (content.local) gpu_->draw(content.local->project(target, content.wand));
        gpu_->read(target.color, target.depth);
        last_fill_ = hole_filler_.fill(target, content.views, content.older, content.splat);
        return;
    }
    // A cut the remote has not rendered yet: the holes filled and what it cuts away hidden on the read-back
    // images, as the CPU backend does both, and the local layer drawn after it there, so that nothing local is
    // hidden with the remote's points.
    gpu_->read(target.color, target.depth);
    last_fill_ = hole_filler_.fill(target, content.views, content.older, content.splat);
    hide_cut_away(target, content.clip_plane, content.background, &pool_);
    if (content.local) content.local->draw(target, pool_, content.wand);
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
        if (gpu_->begin(spec, content.background)) {
            const std::size_t layer = layers_for(content, indexes).front();  // shown_ is the frame's from here
            if (gpu_->draw_asis(*shown_->layers, layer, content.background)) {
                gpu_->read(out);
                return;
            }
        }
    }
    // No view (the background), one the GPU does not hold (no depth), or a screen beyond its limits: as the CPU does it.
    displaynode::draw_asis(view, out, content.background);
}

}  // namespace hrr::displaynode::gl
