#include "displaynode/reproject/triangle_raster.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "common/image/cpu_clones.hpp"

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

// Columns first..last of one row of a large flat triangle (local content) over the remote's geometry: in
// front here, behind there, in runs no predictor learns. The depth test is a select and every pixel of the
// run is written, the colour as a word under a mask: a select of a struct of bytes is control flow to the
// vectoriser, this is a blend. The depth is the same formula as a mesh triangle's, pixel by pixel. Built for
// AVX2 too.
template <bool standard>
HRR_CLONED_FOR_AVX2 void flat_run(float* d, Rgba8* colors, int first, int last, double b_row, double c_row, double b_per_x, double c_per_x,
                                  double ax, double ad, double bd, double cd, Rgba8 color) {
    const auto word = std::bit_cast<std::uint32_t>(color);
    // The colours as words, which GCC lets alias them (may_alias, as char does) at any address (aligned(1)).
    using AliasingWord [[gnu::may_alias, gnu::aligned(1)]] = std::uint32_t;
    auto* words = reinterpret_cast<AliasingWord*>(colors);
    for (int x = first; x <= last; ++x) {
        const double px = x + 0.5;
        const double wb = b_row + (px - ax) * b_per_x, wc = c_row + (px - ax) * c_per_x;
        const double wa = 1.0 - wb - wc;
        const float depth = float(wa * ad + wb * bd + wc * cd), old = d[x];
        const bool wins = standard ? depth < old : depth > old;
        const std::uint32_t mask = 0u - std::uint32_t(wins);
        d[x] = wins ? depth : old;
        words[x] = (word & mask) | (words[x] & ~mask);
    }
}

// Rows top..bottom, columns left..right (already within the band and the target) of one triangle. The
// views come by value and the convention as a template argument: a colour is written as bytes, which may
// alias anything, and what sits behind a reference would be read again after each.
template <bool standard>
void fill(const RasterCorner& a, const RasterCorner& b, const RasterCorner& c, ImageView<float> depths, ImageView<Rgba8> colors, int left,
          int right, int top, int bottom, double inv) {
    // A centre on an edge two triangles share is in both: the corners are floats, whose rounding moves
    // the edge by about 1e-6 of a weight.
    constexpr double edge_slack = 1e-5;
    // Barycentric weights of b and c, linear in the pixel's centre and measured from corner a, as before the
    // runs were found (no cancellation for corners far from the origin): w = (px − a.x)·per_x + (py − a.y)·per_y.
    const double b_per_x = (c.y - a.y) * inv, b_per_y = -(c.x - a.x) * inv;
    const double c_per_x = -(b.y - a.y) * inv, c_per_y = (b.x - a.x) * inv;
    const bool one_color = a.color == b.color && b.color == c.color;  // the local layer's flat shading
    const double ad = a.depth, bd = b.depth, cd = c.depth, ax = a.x;  // converted once, not at every pixel
    const Rgba8 ac = a.color, bc = b.color, cc = c.color;
    // A mesh's triangles at the source's scale span a pixel or two: each pixel of their box is tested. A large
    // one's box is mostly outside it: its rows' runs are found first, which costs three divisions a row and
    // pays from about this width on.
    constexpr int wide_from = 8;
    const bool wide = right - left > wide_from;
    for (int y = top; y <= bottom; ++y) {
        const double py = y + 0.5;
        const double b_row = (py - a.y) * b_per_y, c_row = (py - a.y) * c_per_y;  // the weights at px = a.x
        auto inside = [&](int x) {
            const double px = x + 0.5, wb = b_row + (px - ax) * b_per_x, wc = c_row + (px - ax) * c_per_x, wa = 1.0 - wb - wc;
            return wa >= -edge_slack && wb >= -edge_slack && wc >= -edge_slack;
        };
        int first = left, last = right;
        if (wide) {
            // The columns where every weight can be inside, from each weight's line, a pixel wider each way for
            // rounding; then exactly, by the same test as ever: a triangle's row is one run of pixels, so those
            // between are in, untested.
            double from = left, to = right;
            auto narrow = [&](double at_a, double per_x) {  // weight(px) = at_a + (px − a.x)·per_x >= -slack
                if (per_x > 0) from = std::max(from, a.x + (-edge_slack - at_a) / per_x - 1.5);
                else if (per_x < 0) to = std::min(to, a.x + (-edge_slack - at_a) / per_x + 0.5);
                else if (at_a < -edge_slack) to = from - 1;
            };
            narrow(b_row, b_per_x);
            narrow(c_row, c_per_x);
            narrow(1.0 - b_row - c_row, -b_per_x - c_per_x);
            if (!(from <= to)) continue;
            first = int(std::max(from, double(left)));
            last = int(std::min(to + 1.0, double(right)));
            while (first <= last && !inside(first)) ++first;
            while (last >= first && !inside(last)) --last;
        }
        float* d = depths.row(y);
        Rgba8* col = colors.row(y);
        if (wide && one_color) {
            // A large flat triangle (local content) over the remote's geometry: in front here, behind there, in
            // runs no predictor learns; the depth test is a select, every pixel of the run written.
            flat_run<standard>(d, col, first, last, b_row, c_row, b_per_x, c_per_x, ax, ad, bd, cd, ac);
            continue;
        }
        for (int x = first; x <= last; ++x) {
            const double px = x + 0.5;
            const double wb = b_row + (px - ax) * b_per_x, wc = c_row + (px - ax) * c_per_x;
            const double wa = 1.0 - wb - wc;
            if (!wide && (wa < -edge_slack || wb < -edge_slack || wc < -edge_slack)) continue;
            const float depth = float(wa * ad + wb * bd + wc * cd);
            if (!(standard ? depth < d[x] : depth > d[x])) continue;
            d[x] = depth;
            if (one_color) {
                col[x] = ac;
                continue;
            }
            auto mix = [&](std::uint8_t ca, std::uint8_t cb, std::uint8_t cc_) { return std::uint8_t(wa * ca + wb * cb + wc * cc_ + 0.5); };
            col[x] = {mix(ac.r, bc.r, cc.r), mix(ac.g, bc.g, cc.g), mix(ac.b, bc.b, cc.b), mix(ac.a, bc.a, cc.a)};
        }
    }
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
    if (t.spec.depth_convention == protocol::DepthConvention::standard)
        fill<true>(a, b, c, t.depth, t.color, left, right, top, bottom, 1.0 / area);
    else
        fill<false>(a, b, c, t.depth, t.color, left, right, top, bottom, 1.0 / area);
}

}  // namespace hrr::displaynode
