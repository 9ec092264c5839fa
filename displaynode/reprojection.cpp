#include "displaynode/reprojection.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "common/math/mat4.hpp"
#include "protocol/codec/depth_levels.hpp"

namespace hrr::displaynode {

using namespace protocol;

namespace {

struct Point {
    float x, y;   // target pixel coordinates (centre at +0.5)
    float depth;  // target window depth
    std::uint8_t size;  // 0: no point
};

double ndc_z_low(DepthRange r) { return r == DepthRange::minus_one_to_one ? -1.0 : 0.0; }
double to_ndc_z(double d, DepthRange r) { return r == DepthRange::minus_one_to_one ? 2.0 * d - 1.0 : d; }
double to_window(double z, DepthRange r) { return r == DepthRange::minus_one_to_one ? 0.5 * z + 0.5 : z; }
bool nearer(float a, float b, DepthConvention c) { return c == DepthConvention::standard ? a < b : a > b; }

math::Mat4 pvm_of(const ViewSpec& s) { return math::multiply(s.projection, math::multiply(s.view, s.model)); }

}  // namespace

void clear_target(ReprojectionTarget& t, Rgba8 background) {
    const float far = codec::far_depth(t.spec.depth_convention);
    for (int y = 0; y < t.color.height; ++y) std::fill_n(t.color.row(y), t.color.width, background);
    for (int y = 0; y < t.depth.height; ++y) std::fill_n(t.depth.row(y), t.depth.width, far);
}

bool reproject(const DecodedView& source, ReprojectionTarget& target, Splat splat, ThreadPool& pool, ReprojectionStats* stats) {
    const ViewSpec& s = source.view.spec;
    const auto source_pvm = pvm_of(s);
    const auto target_pvm = pvm_of(target.spec);
    if (!math::all_finite(source_pvm) || !math::all_finite(target_pvm) || math::is_singular(target_pvm)) return false;
    const auto back = math::inverse(source_pvm);
    if (!back) return false;
    // Source NDC → target clip space in one matrix: the scene in between is never materialised.
    const math::Mat4 m = math::multiply(target_pvm, *back);
    const int sw = source.depth.width(), sh = source.depth.height();
    const int tw = target.color.width, th = target.color.height;
    const float source_far = codec::far_depth(s.depth_convention);
    const double low = ndc_z_low(target.spec.depth_range);
    std::vector<Point> points(std::size_t(sw) * std::size_t(sh));
    std::atomic<std::size_t> surface{0}, landed{0};
    pool.parallel_for(std::size_t(sh), [&](std::size_t row) {
        const int y = int(row);
        std::size_t here = 0, in = 0;
        const double ndc_y = 1.0 - 2.0 * (y + 0.5) / sh;
        for (int x = 0; x < sw; ++x) {
            Point& p = points[row * std::size_t(sw) + std::size_t(x)];
            p.size = 0;
            const float d = source.depth.at(x, y);
            if (d == source_far || std::isnan(d)) continue;  // background: never a point
            ++here;
            const double ndc_x = 2.0 * (x + 0.5) / sw - 1.0;
            const math::Vec4 clip = math::transform(m, {ndc_x, ndc_y, to_ndc_z(d, s.depth_range), 1.0});
            if (!(clip[3] > 0.0)) continue;  // behind the target's eye
            const double z = clip[2] / clip[3];
            if (z < low || z > 1.0) continue;
            const double tx = (clip[0] / clip[3] + 1.0) * 0.5 * tw, ty = (1.0 - clip[1] / clip[3]) * 0.5 * th;
            if (!(tx >= 0 && tx < tw && ty >= 0 && ty < th)) continue;
            p = {float(tx), float(ty), float(to_window(z, target.spec.depth_range)), 1};
            ++in;
        }
        surface += here;
        landed += in;
    });
    if (splat == Splat::adaptive) {
        // A point covers the gap to its right and lower neighbours on the same surface, up to 3 pixels.
        pool.parallel_for(std::size_t(sh), [&](std::size_t row) {
            for (int x = 0; x < sw; ++x) {
                Point& p = points[row * std::size_t(sw) + std::size_t(x)];
                if (p.size == 0) continue;
                float gap = 1.0f;
                auto widen = [&](const Point& q) {
                    if (q.size == 0) return;
                    const float dx = std::abs(q.x - p.x), dy = std::abs(q.y - p.y);
                    const float g = std::max(dx, dy);
                    if (g < 3.5f) gap = std::max(gap, g);  // farther apart: another surface, a hole to keep
                };
                if (x + 1 < sw) widen(points[row * std::size_t(sw) + std::size_t(x + 1)]);
                if (int(row) + 1 < sh) widen(points[(row + 1) * std::size_t(sw) + std::size_t(x)]);
                p.size = std::uint8_t(std::clamp(int(std::ceil(gap)), 1, 3));
            }
        });
    }
    // The splat by bands of target rows: each thread owns its rows, so depth tests never race.
    const std::size_t bands = std::max<std::size_t>(1, pool.parallelism());
    const DepthConvention convention = target.spec.depth_convention;
    pool.parallel_for(bands, [&](std::size_t band) {
        const int y0 = int(band * std::size_t(th) / bands), y1 = int((band + 1) * std::size_t(th) / bands);
        for (int sy = 0; sy < sh; ++sy)
            for (int sx = 0; sx < sw; ++sx) {
                const Point& p = points[std::size_t(sy) * std::size_t(sw) + std::size_t(sx)];
                if (p.size == 0) continue;
                const int px = int(p.x), py = int(p.y);
                const int top = py - (p.size - 1) / 2, bottom = top + p.size;
                if (bottom <= y0 || top >= y1) continue;
                const Rgba8 c = source.color.at(sx, sy);
                for (int y = std::max(top, y0); y < std::min(bottom, y1); ++y)
                    for (int x = std::max(px - (p.size - 1) / 2, 0); x < std::min(px - (p.size - 1) / 2 + p.size, tw); ++x) {
                        float& depth = target.depth.at(x, y);
                        if (nearer(p.depth, depth, convention)) {
                            depth = p.depth;
                            target.color.at(x, y) = c;
                        }
                    }
            }
    });
    if (stats) *stats = {surface.load(), landed.load()};
    return true;
}

double hole_fraction(ImageView<const float> depth, DepthConvention convention) {
    const float far = codec::far_depth(convention);
    std::size_t holes = 0;
    for (int y = 0; y < depth.height; ++y) {
        const float* row = depth.row(y);
        int first = -1, last = -1;
        for (int x = 0; x < depth.width; ++x)
            if (row[x] != far) {
                if (first < 0) first = x;
                last = x;
            }
        for (int x = first + 1; x < last; ++x) holes += row[x] == far;
    }
    const std::size_t pixels = depth.pixel_count();
    return pixels == 0 ? 0.0 : double(holes) / double(pixels);
}

}  // namespace hrr::displaynode
