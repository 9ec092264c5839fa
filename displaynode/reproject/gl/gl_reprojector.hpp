#pragma once
// Reprojection on the GPU, as Reprojector does it on the CPU (displaynode/reproject/reprojection.hpp), and `asis` as
// screen_drawing.hpp draws it: a view's colour and depth uploaded as textures, geometry made from the vertex
// id (no per-pixel vertex arrays),
// every source pixel projected through the same matrix in double precision. `points` and `adaptive`: a
// point a pixel, its splat the CPU's box (its own pixel, widened toward the right, lower and lower right
// neighbours on its surface, found in the vertex shader from their projections). `mesh` and `mesh-holes`:
// two triangles a 2×2 block, drawn or cut as the CPU decides, depth and colour interpolated, and the cut
// blocks' corners as points. Depth-tested in the target's own window depth and convention (reversed depth
// in 0..1 through clip control: no precision lost to a remapping).
// Views are uploaded once a frame into texture arrays (GlViewLayers: a layer each, a cube's faces, a node's
// screens' views), which every eye of the frame then draws from: the reprojector's own (upload(), for one
// context) or layers uploaded elsewhere, in a context of the same share group (the node's upload thread).
// Draws into a framebuffer object of the target's size; read() copies it back, rows top first. Needs its
// context current on the calling thread; one target at a time.

#include <memory>
#include <span>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "displaynode/reproject/gl/gl_view_layers.hpp"
#include "displaynode/reproject/local_layer.hpp"
#include "displaynode/reproject/reprojection.hpp"
#include "protocol/messages.hpp"

namespace hrr::displaynode::gl {

class GlReprojector {
public:
    GlReprojector();  // compiles the shaders: throws std::runtime_error with the driver's log if they do not
    ~GlReprojector();
    GlReprojector(const GlReprojector&) = delete;
    GlReprojector& operator=(const GlReprojector&) = delete;

    // A new target: its spec (size, matrices, depth convention and range), cleared to `background` and the
    // far depth. False where the size is 0 or beyond protocol::max_view_extent or the driver's limits. GL
    // errors (out of memory) throw std::runtime_error, here and below.
    bool begin(const protocol::ViewSpec& target, Rgba8 background);
    // Views into layers of the texture arrays; with a pool, the copy into the pixel buffer runs on it. The
    // other layers keep what they hold, unless the arrays had to be made again for these (larger views, more
    // layers): holds() says. A view larger than the driver's textures, whose colour and depth differ in size,
    // or of shapes too mixed to share the arrays within a frame's memory, is not held: draw() refuses its
    // layer. The views' images may change or go once this returns; on a throw, no layer is held.
    using LayerUpload = GlViewLayers::LayerUpload;
    void upload(std::span<const LayerUpload> uploads, ThreadPool* pool = nullptr);
    // Only these views, into layers 0, 1, … in their order.
    void upload(std::span<const DecodedView* const> views, ThreadPool* pool = nullptr);
    bool holds(std::size_t layer) const;
    // No layer held (a new frame), and room for `layers_to_come` layers to be made at the next upload (fewer
    // where that would not fit the arrays' budget): a frame's eyes then upload into arrays of the same size,
    // not making them again one layer at a time.
    void forget(std::size_t layers_to_come = 0);
    // A layer into the target. False, nothing drawn, where Reprojector::reproject would refuse its view
    // (singular or non-finite matrices), or the layer is not held; true for a view with no pixels.
    bool draw(std::size_t layer, Splat splat);
    // The same from layers uploaded elsewhere (ready() called on them in this context).
    bool draw(const GlViewLayers& layers, std::size_t layer, Splat splat);
    // One view, uploaded alone (layer 0) and drawn: for tests and benchmarks.
    bool draw(const DecodedView& source, Splat splat);
    // The local layer's triangles, as LocalLayer::project made them for this target, depth-tested into it
    // with what is drawn: the nearer of remote and local wins at every pixel, as on the CPU.
    void draw(std::span<const LocalLayer::Triangle> triangles);
    // `asis`: a layer's view scaled into the target, each pixel the source pixel nearest its centre, the
    // background where the source has no surface, as screen_drawing.hpp's draw_asis does it; the depth is left
    // as it is. False where the layer is not held.
    bool draw_asis(std::size_t layer, Rgba8 background);
    bool draw_asis(const GlViewLayers& layers, std::size_t layer, Rgba8 background);
    // The target as drawn so far (waits for the GPU), into images of its size (std::invalid_argument if not);
    // its colour alone.
    void read(ImageView<Rgba8> color, ImageView<float> depth);
    void read(ImageView<Rgba8> color);
    void finish();  // waits for the GPU (benchmarks: an upload's cost alone)

private:
    struct Resources;
    std::unique_ptr<Resources> gl_;
    protocol::ViewSpec target_;
};

}  // namespace hrr::displaynode::gl
