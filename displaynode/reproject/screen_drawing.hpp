#pragma once
// A screen's image from the current remote frame, as the display.reprojection
// modes draw it. `asis` (no reprojection): the screen's own view, scaled to the
// screen by nearest pixel (views.scale may make the view smaller); a screen
// whose view the frame lacks shows the background. The reprojecting modes come
// next, behind the same call. Pixel kernels only: no MPI, no I/O.

#include <vector>

#include "common/image/image.hpp"
#include "displaynode/store/frame_store.hpp"

namespace hrr::displaynode {

void draw_asis(const DecodedView* view, ImageView<Rgba8> out, Rgba8 background);

// `from` onto all of `to` by nearest pixel (centres matched, in integers: no drift across wide screens).
void scale_nearest(ImageView<const Rgba8> from, ImageView<Rgba8> to);

// The small "remote link down" mark (CONFIG.md display.link_indicator_s): a red square with a white
// border in the top-left corner, 1/32 of the screen's height, at least 8 pixels.
void draw_link_down_mark(ImageView<Rgba8> out);

// A stereo screen side by side: the left eye's image in the left half, the right's in the right.
void draw_side_by_side(const DecodedView* left, const DecodedView* right, ImageView<Rgba8> out, Rgba8 background);

}  // namespace hrr::displaynode
