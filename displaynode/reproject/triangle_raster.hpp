#pragma once
// One triangle into rows [y0, y1) of a target (a band: one thread's), in the
// target's pixel coordinates and window depth: every pixel centre inside it
// (edges included, so that triangles sharing an edge leave no gap between
// them), depth and colour interpolated, depth-tested. What the meshes of
// reprojection and the nodes' local content are drawn with. Corners must lie
// within a few targets of its edges (callers clip or bound them).

#include "displaynode/reproject/reprojection.hpp"

namespace hrr::displaynode {

// Whether window depth a is nearer the eye than b in that convention.
inline bool nearer(float a, float b, protocol::DepthConvention c) { return c == protocol::DepthConvention::standard ? a < b : a > b; }

struct RasterCorner {
    float x, y;   // target pixels
    float depth;  // target window depth
    Rgba8 color;
};

void rasterise(const RasterCorner& a, const RasterCorner& b, const RasterCorner& c, ReprojectionTarget& target, int y0, int y1);

}  // namespace hrr::displaynode
