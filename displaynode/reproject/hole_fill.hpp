#pragma once
// Holes filled from what the node already has (issue 28; Mark, McMillan and
// Bishop's post-rendering warp with a second reference frame). After the
// newest frame's views are drawn into an eye, a pixel with no surface is a
// hole when none of those views saw background in its direction: it lies
// outside all of them (the rim a moved head brings in) or behind a surface
// they saw (a disocclusion, or a crack `points` leaves). Where one of them saw
// background in that direction, the pixel stays background, so the older
// frame does not bring back there what the newest no longer shows (a cut, a
// part switched off, a model flown aside). In a hole it shows what it had,
// which may be of an earlier timestep or scene: for one remote frame, until
// the frame after replaces it as the one before.
// The holes take what the older frame's views, reprojected into the same eye
// by the same method (`mesh` as `mesh-holes`: its stretched triangles are
// guesses at what neither frame saw), show there; what neither has stays as
// the method left it (mesh-holes keeps its holes open where no older frame
// covers them).
// A direction is judged at infinity, as the reprojection's background never
// moves: a target pixel's direction maps into a source view by one 3×3
// homography (the matrices' rotation parts and projections). Of an older
// view, only the part that can land in the holes is drawn: the box of their
// directions in it, grown by the parallax of its nearest surface for the
// distance between its eye and the target's (a view whose box is empty not at
// all; one whose parallax has no bound, the eyes as far apart as its nearest
// surface, whole). Projections without a perspective divide (orthographic)
// have no such map: with one of them, nothing is filled. Pixel kernels only,
// on the pool by bands of rows.

#include <cstddef>
#include <span>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "displaynode/reproject/reprojection.hpp"

namespace hrr::displaynode {

struct HoleFill {
    std::size_t holes = 0;   // pixels with no surface that no newest view saw as background
    std::size_t filled = 0;  // of those, the pixels an older view filled
    std::size_t views_drawn = 0;  // the older views that may cover a hole, drawn to fill them
    std::size_t source_pixels = 0;  // of those, the pixels drawn: the part near the holes' directions
};

// Keeps its scratch images from one eye to the next (the eye's size), and its crop of an older view while the
// crop keeps its size; a crop of another size is allocated anew. One call at a time.
class HoleFiller {
public:
    explicit HoleFiller(ThreadPool& pool) : pool_(pool), reprojector_(pool) {}

    // `target` holds the newest views drawn (its background where they put nothing); `older`, an older
    // frame's views for the same eye. Nothing is done (zeros) without newest or older views, without holes, or where a
    // view's direction map does not exist (singular, not finite, orthographic).
    HoleFill fill(ReprojectionTarget& target, std::span<const DecodedView* const> newest, std::span<const DecodedView* const> older,
                  Splat splat);

private:
    ThreadPool& pool_;
    Reprojector reprojector_;
    Image<Rgba8> color_;  // the older views drawn for the target
    Image<float> depth_;
    std::vector<std::uint8_t> holes_;  // per target pixel
    DecodedView cropped_;  // the part of an older view that is drawn
};

}  // namespace hrr::displaynode
