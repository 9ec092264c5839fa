#pragma once
// Reprojection on the GPU, as Reprojector does it on the CPU (displaynode/reprojection.hpp): a view's
// colour and depth uploaded as textures, geometry made from the vertex id (no per-pixel vertex arrays),
// every source pixel projected through the same matrix in double precision. `points` and `adaptive`: a
// point a pixel, its splat the CPU's box (its own pixel, widened toward the right, lower and lower right
// neighbours on its surface, found in the vertex shader from their projections). `mesh` and `mesh-holes`:
// two triangles a 2×2 block, drawn or cut as the CPU decides, depth and colour interpolated, and the cut
// blocks' corners as points. Depth-tested in the target's own window depth and convention (reversed depth
// in 0..1 through clip control: no precision lost to a remapping).
// Draws into a framebuffer object of the target's size; read() copies it back, rows top first. Needs its
// context current on the calling thread; one target at a time.

#include <memory>

#include "common/image/image.hpp"
#include "displaynode/reprojection.hpp"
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
    // One view into the target. False, nothing drawn, where Reprojector::reproject would refuse it
    // (singular or non-finite matrices), or the view is larger than the driver's textures.
    bool draw(const DecodedView& source, Splat splat);
    // The target as drawn so far (waits for the GPU), into images of its size (std::invalid_argument if not).
    void read(ImageView<Rgba8> color, ImageView<float> depth);
    // A view's colour and depth into the textures draw() reads (draw() does this itself); finish() waits for
    // the GPU. For benchmarks: the upload's cost alone.
    void upload(const DecodedView& source);
    void finish();

private:
    struct Resources;
    std::unique_ptr<Resources> gl_;
    protocol::ViewSpec target_;
};

}  // namespace hrr::displaynode::gl
