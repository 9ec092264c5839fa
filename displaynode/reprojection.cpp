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

math::Mat4 pvm_of(const ViewSpec& s) { return math::multiply(s.projection, math::multiply(s.view, s.model)); }

// Rows [first, end) of part `i` of `parts` over `rows`.
int part_start(std::size_t i, std::size_t parts, int rows) { return int(i * std::size_t(rows) / parts); }

}  // namespace

// Source pixel → target window as one affine map of (column, row, stored depth, 1) into homogeneous
// (window x, window y, window depth, clip w) and the back-projection's scale: the source's pixel grid and
// depth range folded into the columns, the target's viewport and depth range into the rows. Along a row
// only the column and the depth change, so a pixel costs two multiply-adds an output and one division.
class Reprojector::Projection {
public:
    Projection(const math::Mat4& to_clip, const math::Mat4& back, const ViewSpec& source, int sw, int sh, const ViewSpec& target, int tw,
               int th, bool mesh)
        : convention_(source.depth_convention), tw_(tw), th_(th), mesh_(mesh), sw_(sw) {
        // Source: ndc = (2/sw·col + 1/sw − 1, −2/sh·row + 1 − 1/sh, zs·d + zo, 1).
        const bool source_full = source.depth_range == DepthRange::minus_one_to_one;
        const double zs = source_full ? 2.0 : 1.0, zo = source_full ? -1.0 : 0.0;
        const double in[4][4] = {{2.0 / sw, 0, 0, 1.0 / sw - 1.0}, {0, -2.0 / sh, 0, 1.0 - 1.0 / sh}, {0, 0, zs, zo}, {0, 0, 0, 1}};
        // Target: window x = ½tw·(x + w), y = ½th·(w − y), depth z (0..1) or ½(z + w) (−1..1), all over w.
        const bool target_full = target.depth_range == DepthRange::minus_one_to_one;
        double out[5][4];
        for (int c = 0; c < 4; ++c) {
            const double x = math::at(to_clip, 0, c), y = math::at(to_clip, 1, c), z = math::at(to_clip, 2, c), w = math::at(to_clip, 3, c);
            out[0][c] = 0.5 * tw * (x + w);
            out[1][c] = 0.5 * th * (w - y);
            out[2][c] = target_full ? 0.5 * (z + w) : z;
            out[3][c] = w;
            out[4][c] = math::at(back, 3, c);  // the homogeneous scale of the point back in the scene
        }
        for (int r = 0; r < 5; ++r)
            for (int c = 0; c < 4; ++c) {
                double sum = 0;
                for (int k = 0; k < 4; ++k) sum += out[r][k] * in[k][c];
                form_[r][c] = sum;
            }
    }

    // Row y of the source into out[0, sw): size 0 where no point goes (background, behind the target's eye,
    // beyond its depth range, outside the target or, for a mesh, beyond a margin of half the target around
    // it), 1 inside, 2 a mesh corner outside. Returns the row's surface pixels (those not background).
    std::size_t project_row(ImageView<const float> depth, int y, Point* out, std::vector<double>& scratch) const {
        scratch.resize(4 * std::size_t(sw_));
        double* const xs = scratch.data();
        double* const ys = xs + sw_;
        double* const zs = ys + sw_;
        double* const ws = zs + sw_;
        const float* row = depth.row(y);
        // First every pixel's window position and depth, background or not, in a loop without branches that the
        // compiler vectorises; the coefficients as locals, which no store can alias.
        const double x_col = form_[0][0], x_d = form_[0][2], x_base = form_[0][1] * y + form_[0][3];
        const double y_col = form_[1][0], y_d = form_[1][2], y_base = form_[1][1] * y + form_[1][3];
        const double z_col = form_[2][0], z_d = form_[2][2], z_base = form_[2][1] * y + form_[2][3];
        const double w_col = form_[3][0], w_d = form_[3][2], w_base = form_[3][1] * y + form_[3][3];
        for (int x = 0; x < sw_; ++x) {
            const double col = x, d = row[x];
            const double w = w_base + w_col * col + w_d * d;
            const double inv = 1.0 / w;  // at or behind the eye: inf or NaN, left out below
            ws[x] = w;
            zs[x] = (z_base + z_col * col + z_d * d) * inv;
            xs[x] = (x_base + x_col * col + x_d * d) * inv;
            ys[x] = (y_base + y_col * col + y_d * d) * inv;
        }
        // Then which of them are points.
        std::size_t surface = 0;
        for (int x = 0; x < sw_; ++x) {
            Point& p = out[x];
            p.size = 0;
            const float d = row[x];
            if (codec::is_background(d, convention_)) continue;  // background: never a point
            ++surface;
            if (!(ws[x] > 0.0)) continue;  // behind the target's eye
            const double z = zs[x], tx = xs[x], ty = ys[x];
            if (!(z >= 0.0 && z <= 1.0)) continue;  // NaN too
            // Judged as stored: a double just below the edge can round to a float on it.
            const float fx = float(tx), fy = float(ty);
            const bool inside = fx >= 0 && fx < float(tw_) && fy >= 0 && fy < float(th_);
            // A mesh corner may lie outside, so that triangles reach the target's edges; within a margin of
            // half the target, so that a point near the eye's plane cannot make a triangle of the whole.
            const bool corner = mesh_ && tx >= -0.5 * tw_ && tx < 1.5 * tw_ && ty >= -0.5 * th_ && ty < 1.5 * th_;
            if (!inside && !corner) continue;
            p.x = fx;
            p.y = fy;
            p.depth = float(z);
            // w carries the back-projection's homogeneous scale; divided out, the eye distance (meshes only).
            p.w = mesh_ ? float(std::abs(ws[x] / (form_[4][1] * y + form_[4][3] + form_[4][0] * x + form_[4][2] * d))) : 0.0f;
            p.size = inside ? 1 : 2;
        }
        return surface;
    }

private:
    double form_[5][4];  // rows: window x·w, window y·w, window depth·w, w, scale; columns: col, row, d, 1
    DepthConvention convention_;
    int tw_, th_;
    bool mesh_;
    int sw_;
};

std::optional<Splat> splat_named(std::string_view name) {
    if (name == "points") return Splat::point;
    if (name == "adaptive") return Splat::adaptive;
    if (name == "mesh") return Splat::mesh;
    if (name == "mesh-holes") return Splat::mesh_holes;
    return std::nullopt;
}

void clear_target(ReprojectionTarget& t, Rgba8 background, ThreadPool* pool) {
    const float far = codec::far_depth(t.spec.depth_convention);
    auto clear = [&](std::size_t part, std::size_t parts) {
        for (int y = part_start(part, parts, t.color.height); y < part_start(part + 1, parts, t.color.height); ++y)
            std::fill_n(t.color.row(y), t.color.width, background);
        for (int y = part_start(part, parts, t.depth.height); y < part_start(part + 1, parts, t.depth.height); ++y)
            std::fill_n(t.depth.row(y), t.depth.width, far);
    };
    const std::size_t parts = pool ? pool->parallelism() : 1;
    if (parts == 1 || t.color.height < int(parts)) return clear(0, 1);
    pool->parallel_for(parts, [&](std::size_t part) { clear(part, parts); });
}

bool Reprojector::reproject(const DecodedView& source, ReprojectionTarget& target, Splat splat, ReprojectionStats* stats) {
    const ViewSpec& s = source.view.spec;
    const auto source_pvm = pvm_of(s);
    const auto target_pvm = pvm_of(target.spec);
    if (!math::all_finite(source_pvm) || !math::all_finite(target_pvm) || math::is_singular(target_pvm)) return false;
    const auto back = math::inverse(source_pvm);
    if (!back) return false;
    const int sw = source.depth.width(), sh = source.depth.height();
    const int tw = target.color.width, th = target.color.height;
    if (sw <= 0 || sh <= 0 || tw <= 0 || th <= 0) return true;
    if (tw > max_view_extent || th > max_view_extent) return false;  // beyond what a PointSplat holds
    const bool mesh = (splat == Splat::mesh || splat == Splat::mesh_holes) && sw >= 2 && sh >= 2;  // else points
    // Source NDC → target clip space in one matrix: the scene in between is never materialised.
    const Projection projection(math::multiply(target_pvm, *back), *back, s, sw, sh, target.spec, tw, th, mesh);
    static_assert(std::size_t{max_view_extent} * max_view_extent <= UINT32_MAX, "point indexes are 32-bit");
    const std::size_t chunks = std::min<std::size_t>(std::max<std::size_t>(1, pool_.parallelism()) * 2, std::size_t(sh));
    const std::size_t bands = std::min<std::size_t>(std::max<std::size_t>(1, pool_.parallelism()), std::size_t(th));
    // The band of each target row, looked up: a point asks twice, and a division each would cost more than its splat.
    band_of_row_.resize(std::size_t(th));
    for (std::size_t b = 0; b < bands; ++b)
        std::fill(band_of_row_.begin() + part_start(b, bands, th), band_of_row_.begin() + part_start(b + 1, bands, th), std::uint16_t(b));
    if (scratch_.size() < std::max(chunks, bands)) scratch_.resize(std::max(chunks, bands));
    std::atomic<std::size_t> surface{0}, landed{0};
    if (mesh) {
        points_.resize(std::size_t(sw) * std::size_t(sh));
        sizes_.resize(points_.size());
        pool_.parallel_for(chunks, [&](std::size_t chunk) {
            const int y0 = part_start(chunk, chunks, sh), y1 = part_start(chunk + 1, chunks, sh);
            std::size_t here = 0, in = 0;
            for (int y = y0; y < y1; ++y) {
                Point* row = points_.data() + std::size_t(y) * std::size_t(sw);
                here += projection.project_row(source.depth.view(), y, row, scratch_[chunk]);
                in += std::size_t(std::count_if(row, row + sw, [](const Point& p) { return p.size == 1; }));
            }
            surface += here;
            landed += in;
        });
        draw_mesh(source, target, splat == Splat::mesh_holes, chunks, bands);
    } else {
        draw_points(source, projection, target, splat, bands, surface, landed);
    }
    if (stats) *stats = {surface.load(), landed.load()};
    return true;
}

namespace {

// One pixel of a splat, depth-tested. It is written whether the point wins or not, its old value or the
// point's, so that the test is a select, not a branch no predictor could learn.
template <bool standard>
[[gnu::always_inline]] inline void splat_pixel(float* d, Rgba8* c, float depth, Rgba8 color) {
    const bool wins = standard ? depth < *d : depth > *d;
    *d = wins ? depth : *d;
    *c = wins ? color : *c;
}

// One point's splat into rows [y0, y1) of the target. The views come by value: a colour is written as bytes,
// which may alias anything, and a view behind a reference would be read again after each. Inlined by force:
// it runs once a point, and its views would otherwise go through the stack.
template <bool standard>
[[gnu::always_inline]] inline void draw_splat(ImageView<float> depths, ImageView<Rgba8> colors, int column, int row, int size, float depth,
                                              Rgba8 color, int y0, int y1) {
    const int px = column - (size - 1) / 2, py = row - (size - 1) / 2;
    if (px >= 0 && px + size <= colors.width && py >= y0 && py + size <= y1) {
        // The common case, unrolled by size: loops of one to three steps would cost a mispredicted exit each.
        float* d = depths.row(py) + px;
        Rgba8* c = colors.row(py) + px;
        const std::ptrdiff_t ds = depths.stride, cs = colors.stride;
        switch (size) {
            case 3:
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j) splat_pixel<standard>(d + i * ds + j, c + i * cs + j, depth, color);
                return;
            case 2:
                splat_pixel<standard>(d, c, depth, color);
                splat_pixel<standard>(d + 1, c + 1, depth, color);
                splat_pixel<standard>(d + ds, c + cs, depth, color);
                splat_pixel<standard>(d + ds + 1, c + cs + 1, depth, color);
                return;
            default: splat_pixel<standard>(d, c, depth, color); return;
        }
    }
    const int x0 = std::max(px, 0), x1 = std::min(px + size, colors.width);
    for (int y = std::max(py, y0); y < std::min(py + size, y1); ++y)
        for (int x = x0; x < x1; ++x) splat_pixel<standard>(depths.row(y) + x, colors.row(y) + x, depth, color);
}

}  // namespace

void Reprojector::draw_points(const DecodedView& source, const Projection& projection, ReprojectionTarget& target, Splat splat,
                              std::size_t bands, std::atomic<std::size_t>& surface, std::atomic<std::size_t>& landed) {
    if (rows_.size() < bands) rows_.resize(bands);
    deferred_.resize(bands);
    for (auto& part : deferred_) {
        part.resize(bands);
        for (auto& b : part) b.clear();
    }
    const bool standard = target.spec.depth_convention == DepthConvention::standard, adaptive = splat == Splat::adaptive;
    // The depth convention and the sizing chosen once a task, as template arguments, not once a pixel.
    using Part = void (Reprojector::*)(std::size_t, std::size_t, const DecodedView&, const Projection&, ImageView<float>, ImageView<Rgba8>,
                                       std::size_t&, std::size_t&);
    const Part draw = standard ? (adaptive ? &Reprojector::draw_part<true, true> : &Reprojector::draw_part<true, false>)
                               : (adaptive ? &Reprojector::draw_part<false, true> : &Reprojector::draw_part<false, false>);
    pool_.parallel_for(bands, [&](std::size_t part) {
        std::size_t here = 0, in = 0;
        (this->*draw)(part, bands, source, projection, target.depth, target.color, here, in);
        surface += here;
        landed += in;
    });
    const int th = target.color.height;
    pool_.parallel_for(bands, [&](std::size_t band) {
        const int y0 = part_start(band, bands, th), y1 = part_start(band + 1, bands, th);
        for (const auto& part : deferred_)
            for (const PointSplat& p : part[band])
                if (standard)
                    draw_splat<true>(target.depth, target.color, p.column, p.row, p.size, p.depth, p.color, y0, y1);
                else
                    draw_splat<false>(target.depth, target.color, p.column, p.row, p.size, p.depth, p.color, y0, y1);
    });
}

// Part `part` of the source rows is projected and splatted by one task, which owns band `part` of the
// target's rows: the same share of each, so that for a view near the target's pose most points land in the
// band of their own task and are drawn at once; any other waits, sized, with its colour, for its band's
// owner (0.1 % of them for the bench's 1 cm move). Where two points tie exactly in depth, the first drawn
// stays: with one thread that is the first in the source's order; with more, a waiting point comes after its
// band's own, so which of two tied points shows can depend on the number of threads (never whether a pixel
// is drawn, nor its depth). Adaptive: a point's size is the gap to its right and lower neighbours on the same surface, up
// to 3 pixels, so the task projects its rows and the one below, two rows at a time.
template <bool standard, bool adaptive>
void Reprojector::draw_part(std::size_t part, std::size_t bands, const DecodedView& source, const Projection& projection,
                            ImageView<float> depths, ImageView<Rgba8> colors, std::size_t& surface, std::size_t& landed) {
    const int sw = source.depth.width(), sh = source.depth.height(), th = colors.height;
    const int y0 = part_start(part, bands, sh), y1 = part_start(part + 1, bands, sh);
    const int own_top = part_start(part, bands, th), own_end = part_start(part + 1, bands, th);
    if (y0 >= y1) return;
    auto& rows = rows_[part];
    rows.resize(2 * std::size_t(sw));
    Point* here = rows.data();
    Point* below = here + sw;
    auto& waiting = deferred_[part];
    const ImageView<const float> source_depth = source.depth.view();
    auto& scratch = scratch_[part];
    std::size_t surface_here = projection.project_row(source_depth, y0, here, scratch), in = 0;
    for (int y = y0; y < y1; ++y) {
        const bool has_below = adaptive && y + 1 < sh;  // the next part's first row, too
        if (y + 1 < y1 || has_below) {
            const std::size_t s = projection.project_row(source_depth, y + 1, below, scratch);
            if (y + 1 < y1) surface_here += s;
        }
        const Rgba8* source_colors = source.color.view().row(y);
        for (int x = 0; x < sw; ++x) {
            const Point p = here[x];
            if (p.size == 0) continue;
            ++in;
            int size = 1;
            if constexpr (adaptive) {
                float gap = 1.0f;
                auto widen = [&](const Point& q) {
                    if (q.size == 0) return;
                    const float g = std::max(std::abs(q.x - p.x), std::abs(q.y - p.y));
                    if (g < 3.5f) gap = std::max(gap, g);  // farther apart: another surface, a hole to keep
                };
                if (x + 1 < sw) widen(here[x + 1]);
                if (has_below) widen(below[x]);
                size = 1 + int(gap > 1.0f) + int(gap > 2.0f);  // ceil(gap), at most 3: libm's ceil costs more than the splat
            }
            const int column = int(p.x), row = int(p.y);
            const int top = std::max(0, row - (size - 1) / 2), bottom = std::min(th - 1, row - (size - 1) / 2 + size - 1);
            const Rgba8 color = source_colors[x];
            if (top >= own_top && bottom < own_end) {
                draw_splat<standard>(depths, colors, column, row, size, p.depth, color, own_top, own_end);
                continue;
            }
            const PointSplat record{std::uint16_t(column), std::uint16_t(size), std::uint16_t(row), p.depth, color};
            for (std::size_t b = band_of_row_[std::size_t(top)]; b <= band_of_row_[std::size_t(bottom)]; ++b) waiting[b].push_back(record);
        }
        std::swap(here, below);
    }
    surface = surface_here;
    landed = in;
}

void Reprojector::draw_mesh(const DecodedView& source, ReprojectionTarget& target, bool holes, std::size_t chunks, std::size_t bands) {
    const int sw = source.depth.width(), sh = source.depth.height();
    const int th = target.color.height;
    auto band_of = [&](int y) { return std::size_t(band_of_row_[std::size_t(std::clamp(y, 0, th - 1))]); };
    buckets_.resize(chunks);
    for (auto& c : buckets_) {
        c.resize(bands);
        for (auto& b : c) b.clear();
    }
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
