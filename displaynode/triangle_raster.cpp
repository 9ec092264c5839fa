#include "displaynode/triangle_raster.hpp"

#include <algorithm>
#include <cmath>

namespace hrr::displaynode {

namespace {

// floor and ceil without libm's calls (the baseline x86-64 has no rounding instruction), for the
// corners' range (half a target beyond its edges).
int floor_of(float v) {
    const int i = int(v);
    return i - (float(i) > v);
}
int ceil_of(float v) {
    const int i = int(v);
    return i + (float(i) < v);
}

}  // namespace

void rasterise(const RasterCorner& a, const RasterCorner& b, const RasterCorner& c, ReprojectionTarget& t, int y0, int y1) {
    // Most triangles of a mesh at about the source's scale hold no pixel centre, or one: the bounds first.
    const int tw = t.color.width;
    const int left = std::max(0, floor_of(std::min({a.x, b.x, c.x}) - 0.5f));
    const int right = std::min(tw - 1, ceil_of(std::max({a.x, b.x, c.x}) - 0.5f));
    const int top = std::max(y0, floor_of(std::min({a.y, b.y, c.y}) - 0.5f));
    const int bottom = std::min(y1 - 1, ceil_of(std::max({a.y, b.y, c.y}) - 0.5f));
    if (left > right || top > bottom) return;
    const double area = double(b.x - a.x) * (c.y - a.y) - double(b.y - a.y) * (c.x - a.x);
    if (!(std::abs(area) > 1e-12)) return;  // degenerate, or NaN
    const double inv = 1.0 / area;
    // A centre on an edge two triangles share is in both: the corners are floats, whose rounding moves
    // the edge by about 1e-6 of a weight.
    constexpr double edge_slack = 1e-5;
    const protocol::DepthConvention convention = t.spec.depth_convention;
    for (int y = top; y <= bottom; ++y) {
        const double py = y + 0.5;
        for (int x = left; x <= right; ++x) {
            const double px = x + 0.5;
            // Barycentric weights of b and c; a's is what is left. The same sign as the area: inside.
            const double wb = ((px - a.x) * (c.y - a.y) - (py - a.y) * (c.x - a.x)) * inv;
            const double wc = ((b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x)) * inv;
            const double wa = 1.0 - wb - wc;
            if (wa < -edge_slack || wb < -edge_slack || wc < -edge_slack) continue;
            const float depth = float(wa * a.depth + wb * b.depth + wc * c.depth);
            float& here = t.depth.at(x, y);
            if (!nearer(depth, here, convention)) continue;
            here = depth;
            auto mix = [&](std::uint8_t ca, std::uint8_t cb, std::uint8_t cc) { return std::uint8_t(wa * ca + wb * cb + wc * cc + 0.5); };
            t.color.at(x, y) = {mix(a.color.r, b.color.r, c.color.r), mix(a.color.g, b.color.g, c.color.g), mix(a.color.b, b.color.b, c.color.b),
                                mix(a.color.a, b.color.a, c.color.a)};
        }
    }
}


}  // namespace hrr::displaynode
