#include "displaynode/reprojection.hpp"

#include "displaynode/triangle_raster.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "common/math/mat4.hpp"
#include "protocol/codec/depth_levels.hpp"

namespace hrr::displaynode {

using namespace protocol;

namespace {

double ndc_z_low(DepthRange r) { return r == DepthRange::minus_one_to_one ? -1.0 : 0.0; }
double to_ndc_z(double d, DepthRange r) { return r == DepthRange::minus_one_to_one ? 2.0 * d - 1.0 : d; }
double to_window(double z, DepthRange r) { return r == DepthRange::minus_one_to_one ? 0.5 * z + 0.5 : z; }

math::Mat4 pvm_of(const ViewSpec& s) { return math::multiply(s.projection, math::multiply(s.view, s.model)); }

// Rows [first, end) of part `i` of `parts` over `rows`, and the part a row is in: exact inverses.
int part_start(std::size_t i, std::size_t parts, int rows) { return int(i * std::size_t(rows) / parts); }
std::size_t part_of(int row, std::size_t parts, int rows) { return (std::size_t(row + 1) * parts - 1) / std::size_t(rows); }

}  // namespace

std::optional<Splat> splat_named(std::string_view name) {
    if (name == "points") return Splat::point;
    if (name == "adaptive") return Splat::adaptive;
    if (name == "mesh") return Splat::mesh;
    if (name == "mesh-holes") return Splat::mesh_holes;
    return std::nullopt;
}

void clear_target(ReprojectionTarget& t, Rgba8 background) {
    const float far = codec::far_depth(t.spec.depth_convention);
    for (int y = 0; y < t.color.height; ++y) std::fill_n(t.color.row(y), t.color.width, background);
    for (int y = 0; y < t.depth.height; ++y) std::fill_n(t.depth.row(y), t.depth.width, far);
}

bool Reprojector::reproject(const DecodedView& source, ReprojectionTarget& target, Splat splat, ReprojectionStats* stats) {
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
    if (sw <= 0 || sh <= 0 || tw <= 0 || th <= 0) return true;
    const double low = ndc_z_low(target.spec.depth_range);
    const bool mesh = splat == Splat::mesh || splat == Splat::mesh_holes;
    points_.resize(std::size_t(sw) * std::size_t(sh));
    sizes_.resize(points_.size());
    static_assert(std::size_t{max_view_extent} * max_view_extent <= UINT32_MAX, "point indexes are 32-bit");
    const std::size_t chunks = std::min<std::size_t>(std::max<std::size_t>(1, pool_.parallelism()) * 2, std::size_t(sh));
    const std::size_t bands = std::min<std::size_t>(std::max<std::size_t>(1, pool_.parallelism()), std::size_t(th));
    buckets_.resize(chunks);
    for (auto& c : buckets_) {
        c.resize(bands);
        for (auto& b : c) b.clear();
    }
    std::atomic<std::size_t> surface{0}, landed{0};
    pool_.parallel_for(chunks, [&](std::size_t chunk) {
        const int y0 = part_start(chunk, chunks, sh), y1 = part_start(chunk + 1, chunks, sh);
        std::size_t here = 0, in = 0;
        for (int y = y0; y < y1; ++y) {
            const double ndc_y = 1.0 - 2.0 * (y + 0.5) / sh;
            for (int x = 0; x < sw; ++x) {
                Point& p = points_[std::size_t(y) * std::size_t(sw) + std::size_t(x)];
                p.size = 0;
                const float d = source.depth.at(x, y);
                if (codec::is_background(d, s.depth_convention)) continue;  // background: never a point
                ++here;
                const double ndc_x = 2.0 * (x + 0.5) / sw - 1.0;
                const double ndc_z = to_ndc_z(d, s.depth_range);
                const math::Vec4 clip = math::transform(m, {ndc_x, ndc_y, ndc_z, 1.0});
                if (!(clip[3] > 0.0)) continue;  // behind the target's eye
                const double z = clip[2] / clip[3];
                if (!(z >= low && z <= 1.0)) continue;  // NaN too
                const double tx = (clip[0] / clip[3] + 1.0) * 0.5 * tw, ty = (1.0 - clip[1] / clip[3]) * 0.5 * th;
                // Judged as stored: a double just below the edge can round to a float on it.
                const float fx = float(tx), fy = float(ty);
                const bool inside = fx >= 0 && fx < float(tw) && fy >= 0 && fy < float(th);
                // A mesh corner may lie outside, so that triangles reach the target's edges; within a margin
                // of half the target, so that a point near the eye's plane cannot make a triangle of the whole.
                const bool corner = mesh && tx >= -0.5 * tw && tx < 1.5 * tw && ty >= -0.5 * th && ty < 1.5 * th;
                if (!inside && !corner) continue;
                // clip[3] carries the back-projection's homogeneous scale; divided out, the eye distance.
                const double scale = (*back)[3] * ndc_x + (*back)[7] * ndc_y + (*back)[11] * ndc_z + (*back)[15];
                p = {fx, fy, float(to_window(z, target.spec.depth_range)), float(std::abs(clip[3] / scale)), std::uint8_t(inside ? 1 : 2)};
                in += inside;
            }
        }
        surface += here;
        landed += in;
    });
    if (mesh && sw >= 2 && sh >= 2)  // a source one pixel wide or high has no 2×2 block: points
        draw_mesh(source, target, splat == Splat::mesh_holes, chunks, bands);
    else
        draw_points(source, target, splat, chunks, bands);
    if (stats) *stats = {surface.load(), landed.load()};
    return true;
}

void Reprojector::draw_points(const DecodedView& source, ReprojectionTarget& target, Splat splat, std::size_t chunks, std::size_t bands) {
    const int sw = source.depth.width(), sh = source.depth.height();
    const int tw = target.color.width, th = target.color.height;
    auto band_of = [&](int y) { return part_of(y, bands, th); };
    // Sizes (adaptive: the gap to the right and lower neighbours on the same surface, up to 3 pixels),
    // then each point into the bands of target rows it touches.
    pool_.parallel_for(chunks, [&](std::size_t chunk) {
        const int y0 = part_start(chunk, chunks, sh), y1 = part_start(chunk + 1, chunks, sh);
        auto& mine = buckets_[chunk];
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < sw; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(sw) + std::size_t(x);
                const Point& p = points_[i];
                if (p.size == 0) continue;
                // Sizes go apart from the points: a neighbour in the next chunk is read while its own thread runs.
                int size = 1;
                if (splat == Splat::adaptive) {
                    float gap = 1.0f;
                    auto widen = [&](const Point& q) {
                        if (q.size == 0) return;
                        const float g = std::max(std::abs(q.x - p.x), std::abs(q.y - p.y));
                        if (g < 3.5f) gap = std::max(gap, g);  // farther apart: another surface, a hole to keep
                    };
                    if (x + 1 < sw) widen(points_[i + 1]);
                    if (y + 1 < sh) widen(points_[i + std::size_t(sw)]);
                    size = std::clamp(int(std::ceil(gap)), 1, 3);
                }
                sizes_[i] = std::uint8_t(size);
                const int top = std::max(0, int(p.y) - (size - 1) / 2), bottom = std::min(th - 1, int(p.y) - (size - 1) / 2 + size - 1);
                for (std::size_t b = band_of(top); b <= band_of(bottom); ++b) mine[b].push_back(std::uint32_t(i));
            }
    });
    const DepthConvention convention = target.spec.depth_convention;
    pool_.parallel_for(bands, [&](std::size_t band) {
        const int y0 = part_start(band, bands, th), y1 = part_start(band + 1, bands, th);
        for (const auto& chunk : buckets_)
            for (std::uint32_t i : chunk[band]) {
                const Point& p = points_[i];
                const int size = sizes_[i];
                const int px = int(p.x) - (size - 1) / 2, py = int(p.y) - (size - 1) / 2;
                const Rgba8 c = source.color.data()[i];
                for (int y = std::max(py, y0); y < std::min(py + size, y1); ++y)
                    for (int x = std::max(px, 0); x < std::min(px + size, tw); ++x) {
                        float& depth = target.depth.at(x, y);
                        if (nearer(p.depth, depth, convention)) {
                            depth = p.depth;
                            target.color.at(x, y) = c;
                        }
                    }
            }
    });
}

void Reprojector::draw_mesh(const DecodedView& source, ReprojectionTarget& target, bool holes, std::size_t chunks, std::size_t bands) {
    const int sw = source.depth.width(), sh = source.depth.height();
    const int th = target.color.height;
    auto band_of = [&](int y) { return part_of(std::clamp(y, 0, th - 1), bands, th); };
    // A triangle of corners i, j, k is drawn when all three are points and, with holes, it spans no depth edge.
    constexpr std::uint8_t first = 1, second = 2, cut = 4;
    // first or second when that triangle is drawn; cut when it is not, but has a corner that is a point (a
    // depth edge, or the rim of the background); 0 when none of its corners is.
    auto triangle = [&](std::size_t i, std::size_t j, std::size_t k, std::uint8_t drawn_bit) -> std::uint8_t {
        const Point &p = points_[i], &q = points_[j], &r = points_[k];
        if (p.size == 0 || q.size == 0 || r.size == 0) return p.size || q.size || r.size ? cut : std::uint8_t(0);
        if (!holes) return drawn_bit;
        const float lo = std::min({p.w, q.w, r.w}), hi = std::max({p.w, q.w, r.w});
        return hi - lo <= float(mesh_edge_ratio) * lo ? drawn_bit : cut;
    };
    // Each 2×2 block of source pixels, by its top-left corner: two triangles, (tl, tr, bl) and (tr, br, bl).
    // sizes_ says which of them are drawn, and whether one was cut: then the block's corners are drawn as
    // points too, so that a pixel none of whose triangles is drawn (a part one pixel thin, against the
    // background or across an edge) still shows, as it would with `points`. The block goes into the bands
    // its triangles touch.
    pool_.parallel_for(chunks, [&](std::size_t chunk) {
        const int y0 = part_start(chunk, chunks, sh), y1 = std::min(part_start(chunk + 1, chunks, sh), sh - 1);
        auto& mine = buckets_[chunk];
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x + 1 < sw; ++x) {
                const std::size_t tl = std::size_t(y) * std::size_t(sw) + std::size_t(x), tr = tl + 1, bl = tl + std::size_t(sw), br = bl + 1;
                const std::uint8_t which = std::uint8_t(triangle(tl, tr, bl, first) | triangle(tr, br, bl, second));
                sizes_[tl] = which;
                if (!which) continue;
                float top = 1e30f, bottom = -1e30f;
                for (std::size_t i : {tl, tr, bl, br})
                    if (points_[i].size) {
                        top = std::min(top, points_[i].y);
                        bottom = std::max(bottom, points_[i].y);
                    }
                if (bottom < 0 || top >= float(th)) continue;
                for (std::size_t b = band_of(int(top)); b <= band_of(int(bottom)); ++b) mine[b].push_back(std::uint32_t(tl));
            }
    });
    pool_.parallel_for(bands, [&](std::size_t band) {
        const int y0 = part_start(band, bands, th), y1 = part_start(band + 1, bands, th);
        auto corner = [&](std::size_t i) { return RasterCorner{points_[i].x, points_[i].y, points_[i].depth, source.color.data()[i]}; };
        for (const auto& chunk : buckets_)
            for (std::uint32_t tl : chunk[band]) {
                const std::size_t tr = tl + 1, bl = tl + std::size_t(sw), br = bl + 1;
                const std::uint8_t which = sizes_[tl];
                if (which & first) rasterise(corner(tl), corner(tr), corner(bl), target, y0, y1);
                if (which & second) rasterise(corner(tr), corner(br), corner(bl), target, y0, y1);
                if (which & cut)
                    for (const std::size_t i : {std::size_t(tl), tr, bl, br}) {
                        const Point& p = points_[i];
                        const int x = int(p.x), y = int(p.y);
                        if (p.size != 1 || y < y0 || y >= y1) continue;
                        float& depth = target.depth.at(x, y);
                        if (nearer(p.depth, depth, target.spec.depth_convention)) {
                            depth = p.depth;
                            target.color.at(x, y) = source.color.data()[i];
                        }
                    }
            }
    });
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
