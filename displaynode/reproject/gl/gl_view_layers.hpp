#pragma once
// A frame's views on the GPU: its colour (RGBA8) and depth (R32F) in two texture arrays, a layer a view (a
// cube's faces, a node's screens' views), and what each layer holds. Uploaded through a StagingRing: two pixel
// buffers the CPU writes through a persistent, coherent mapping, the transfer into the textures the GPU's,
// and a buffer written again only once the GPU is done with it.
// GL objects are shared between the contexts of one share group: the layers may be uploaded in one context
// (the node's upload thread) and drawn in another (its drawing thread), one thread at a time, handed over
// between them with a fence. Made, used and destroyed with a context of the group current.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "displaynode/store/frame_store.hpp"
#include "protocol/messages.hpp"

namespace hrr::displaynode::gl {

class StagingRing {
public:
    StagingRing();
    ~StagingRing();
    StagingRing(const StagingRing&) = delete;
    StagingRing& operator=(const StagingRing&) = delete;

    struct Buffer;
    // The next buffer of the ring, once the GPU has finished reading it, with room for `bytes`.
    Buffer& next(std::size_t bytes);

private:
    std::vector<std::unique_ptr<Buffer>> buffers_;
    std::size_t next_ = 0;
};

class GlViewLayers {
public:
    GlViewLayers();  // the driver's limits read; no storage yet
    ~GlViewLayers();
    GlViewLayers(const GlViewLayers&) = delete;
    GlViewLayers& operator=(const GlViewLayers&) = delete;

    // What a layer holds: its view's spec and size; held where its images are there to draw (uploaded, and not
    // lost to a reallocation since), empty where the view has no pixels (drawn as nothing).
    struct Layer {
        protocol::ViewSpec spec;
        int width = 0, height = 0;
        bool held = false, empty = false;
    };
    struct LayerUpload {
        std::size_t layer;
        const DecodedView* view;
    };
    // Views into their layers; with a pool, the copy into the pixel buffer runs on it. The other layers keep
    // what they hold, unless the arrays had to be made again for these (larger views, more layers). A view
    // larger than the driver's textures, whose colour and depth differ in size, or of shapes too mixed to share
    // the arrays within a frame's memory, is not held. The views' images may change or go once this returns.
    // GL errors (out of memory) throw std::runtime_error; then no layer is held.
    void upload(std::span<const LayerUpload> uploads, StagingRing& staging, ThreadPool* pool = nullptr);
    bool holds(std::size_t layer) const;
    // Held or empty: drawable. Null where it is neither.
    const Layer* drawable(std::size_t layer) const;
    // No layer held (a new frame), and room for `layers_to_come` layers to be made at the next upload (fewer
    // where that would not fit the arrays' budget): a frame's eyes then upload into arrays of the same size,
    // not making them again one layer at a time.
    void forget(std::size_t layers_to_come = 0);

    // The layers passing from one context to another (the upload thread's to the drawing thread's, and back
    // once drawn): a fence after the last commands that used them, flushed, in the context that gives them;
    // the taking context's GPU (not its thread) made to wait on it before anything it does with them next.
    void hand_over();
    void take_over();

    unsigned depth_texture() const { return depth_texture_; }
    unsigned color_texture() const { return color_texture_; }

private:
    void upload_or_throw(std::span<const LayerUpload> uploads, StagingRing& staging, ThreadPool* pool);
    void size_arrays(int width, int height, int layers);

    unsigned depth_texture_ = 0, color_texture_ = 0;  // 2D array textures
    int array_width_ = 0, array_height_ = 0, array_layers_ = 0;  // their allocation
    int max_source_ = 0, max_layers_ = 0;                        // the driver's limits
    std::vector<Layer> layers_;
    std::size_t planned_layers_ = 0;
    bool fresh_frame_ = true;  // no upload since forget()
    void* handed_over_ = nullptr;  // GLsync: the fence of hand_over()
};

}  // namespace hrr::displaynode::gl
