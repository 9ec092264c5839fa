#include "displaynode/reproject/reprojection.hpp"

#include "displaynode/reproject/triangle_raster.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "common/image/cpu_clones.hpp"
#include "common/math/mat4.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "views/depth_convention.hpp"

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
        const views::WindowToNdc source_depth = views::window_to_ndc(source.depth_range);
        const double zs = source_depth.scale, zo = source_depth.offset;
        const double in[4][4] = {{2.0 / sw, 0, 0, 1.0 / sw - 1.0}, {0, -2.0 / sh, 0, 1.0 - 1.0 / sh}, {0, 0, zs, zo}, {0, 0, 0, 1}};
        // Target: window x = ½tw·(x + w), y = ½th·(w − y), depth z (0..1) or ½(z + w) (−1..1), all over w.
        const views::WindowToNdc target_depth = views::window_to_ndc(target.depth_range);
        double out[5][4];
        for (int c = 0; c < 4; ++c) {
            const double x = math::at(to_clip, 0, c), y = math::at(to_clip, 1, c), z = math::at(to_clip, 2, c), w = math::at(to_clip, 3, c);
            out[0][c] = 0.5 * tw * (x + w);
            out[1][c] = 0.5 * th * (w - y);
            out[2][c] = (z - target_depth.offset * w) / target_depth.scale;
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

    // Row y of the source into out at [at, at + sw): kind 0 where no point goes (background, behind the
    // target's eye, beyond its depth range, outside the target or, for a mesh, beyond a margin of half the
    // target around it), 1 inside, 2 a mesh corner outside. Returns the row's surface pixels (those not
    // background). Every loop here is without branches, for the vectoriser (and built for AVX2 too); the
    // coefficients are locals, which no store can alias.
    HRR_CLONED_FOR_AVX2 std::size_t project_row(ImageView<const float> depth, int y, Points& out, std::size_t at,
                                                std::vector<double>& scratch) const {
        scratch.resize(4 * std::size_t(sw_));
        double* const xs = scratch.data();
        double* const ys = xs + sw_;
        double* const zs = ys + sw_;
        double* const ws = zs + sw_;
        const float* row = depth.row(y);
        // First every pixel's window position and depth, background or not.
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
        // Then which of them are points (kind as 16 bits: with bytes, GCC 12 gives up on the loop).
        float* const px = out.x.data() + at;
        float* const py = out.y.data() + at;
        float* const pd = out.depth.data() + at;
        std::uint16_t* const kind = out.kind.data() + at;
        const double far = codec::far_depth(convention_), ftw = tw_, fth = th_;
        const double corner_x0 = mesh_ ? -0.5 * tw_ : 0.0, corner_x1 = mesh_ ? 1.5 * tw_ : 0.0;
        const double corner_y0 = mesh_ ? -0.5 * th_ : 0.0, corner_y1 = mesh_ ? 1.5 * th_ : 0.0;
        int surface = 0;
        const int n = sw_;  // a local: kind's bytes may alias any member
        for (int x = 0; x < n; ++x) {
            // Every test in double, so that the vectoriser's masks are all of one width; & and |, not && and
            // ||: each test is a lane's mask, not a branch.
            const double d = row[x];
            const bool background = (d == far) | (d != d);  // codec::is_background, NaN too
            const double z = zs[x], tx = xs[x], ty = ys[x];
            // Behind the target's eye, or beyond its depth range (NaN too).
            const bool seen = !background & (ws[x] > 0.0) & (z >= 0.0) & (z <= 1.0);
            // Judged as stored: a double just below the edge can round to a float on it.
            const float fx = float(tx), fy = float(ty);
            const double sx = fx, sy = fy;
            const bool inside = seen & (sx >= 0) & (sx < ftw) & (sy >= 0) & (sy < fth);
            // A mesh corner may lie outside, so that triangles reach the target's edges; within a margin of
            // half the target, so that a point near the eye's plane cannot make a triangle of the whole.
            const bool corner = seen & !inside & (tx >= corner_x0) & (tx < corner_x1) & (ty >= corner_y0) & (ty < corner_y1);
            const bool point = inside | corner;
            surface += int(!background);
            px[x] = point ? fx : 0.0f;
            py[x] = point ? fy : 0.0f;
            pd[x] = float(z);
            kind[x] = std::uint16_t(int(inside) | int(corner) << 1);
        }
        if (!mesh_) {
            // The pixel each point falls in (every point is inside; where none is, x and y are 0). A loop of its
            // own: with 16-bit stores beside the doubles above, GCC 12 gives up on that one.
            std::int16_t* const column = out.column.data() + at;
            std::int16_t* const pixel_row = out.row.data() + at;
            for (int x = 0; x < n; ++x) {
                column[x] = std::int16_t(int(px[x]));
                pixel_row[x] = std::int16_t(int(py[x]));
            }
        } else {
            // w carries the back-projection's homogeneous scale; divided out, the eye distance.
            float* const pw = out.w.data() + at;
            for (int x = 0; x < n; ++x)
                pw[x] = float(std::abs(ws[x] / (form_[4][1] * y + form_[4][3] + form_[4][0] * x + form_[4][2] * row[x])));
        }
        return std::size_t(surface);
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

bool Reprojector::reproject(const DecodedView& source, ReprojectionTarget& target, Splat splat, ReprojectionStats* stats,
                             std::optional<Rgba8> clear_first) {
    // Drawn or not, a target asked to be cleared is: points clear their band's rows as they reach them
    // (draw_part), every other way clears it first.
    auto cleared = [&](bool drawn) {
        if (clear_first) clear_target(target, *clear_first, &pool_);
        return drawn;
    };
    const ViewSpec& s = source.view.spec;
    const auto source_pvm = pvm_of(s);
    const auto target_pvm = pvm_of(target.spec);
    if (!math::all_finite(source_pvm) || !math::all_finite(target_pvm) || math::is_singular(target_pvm)) return cleared(false);
    const auto back = math::inverse(source_pvm);
    if (!back) return cleared(false);
    const int sw = source.depth.width(), sh = source.depth.height();
    const int tw = target.color.width, th = target.color.height;
    if (sw <= 0 || sh <= 0 || tw <= 0 || th <= 0) return cleared(true);
    if (tw > max_view_extent || th > max_view_extent) return cleared(false);  // beyond what a PointSplat holds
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
    if (mesh) {
        cleared(true);
        std::atomic<std::size_t> surface{0}, landed{0};
        points_.resize(std::size_t(sw) * std::size_t(sh), true);
        sizes_.resize(std::size_t(sw) * std::size_t(sh));
        pool_.parallel_for(chunks, [&](std::size_t chunk) {
            const int y0 = part_start(chunk, chunks, sh), y1 = part_start(chunk + 1, chunks, sh);
            std::size_t here = 0, in = 0;
            for (int y = y0; y < y1; ++y) {
                const std::size_t at = std::size_t(y) * std::size_t(sw);
                here += projection.project_row(source.depth.view(), y, points_, at, scratch_[chunk]);
                const auto kinds = points_.kind.begin() + std::ptrdiff_t(at);
                in += std::size_t(std::count(kinds, kinds + sw, std::uint16_t{1}));
            }
            surface += here;
            landed += in;
        });
        draw_mesh(source, target, splat == Splat::mesh_holes, chunks, bands);
        if (stats) *stats = {surface.load(), landed.load(), 0};
        return true;
    }
    const Counts counts = draw_points(source, projection, target, splat, bands, clear_first ? &*clear_first : nullptr);
    if (stats) *stats = {counts.surface, counts.landed, counts.written};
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

// One point's splat into rows [y0, y1) of the target: width × height pixels from (column, row) right and
// down, within the target (a splat reaches no further than the pixels of points inside it). The views come by value: a colour is written as bytes,
// which may alias anything, and a view behind a reference would be read again after each. Inlined by force:
// it runs once a point, and its views would otherwise go through the stack.
template <bool standard>
[[gnu::always_inline]] inline void draw_splat(ImageView<float> depths, ImageView<Rgba8> colors, int column, int row, int width, int height,
                                              float depth, Rgba8 color, int y0, int y1) {
    if (row >= y0 && row + height <= y1) {
        // The common cases, unrolled: loops of one or two steps would cost a mispredicted exit each.
        float* d = depths.row(row) + column;
        Rgba8* c = colors.row(row) + column;
        const std::ptrdiff_t ds = depths.stride, cs = colors.stride;
        switch (width | height << 2) {
            case 1 | 1 << 2: splat_pixel<standard>(d, c, depth, color); return;
            case 2 | 1 << 2:
                splat_pixel<standard>(d, c, depth, color);
                splat_pixel<standard>(d + 1, c + 1, depth, color);
                return;
            case 1 | 2 << 2:
                splat_pixel<standard>(d, c, depth, color);
                splat_pixel<standard>(d + ds, c + cs, depth, color);
                return;
            case 2 | 2 << 2:
                splat_pixel<standard>(d, c, depth, color);
                splat_pixel<standard>(d + 1, c + 1, depth, color);
                splat_pixel<standard>(d + ds, c + cs, depth, color);
                splat_pixel<standard>(d + ds + 1, c + cs + 1, depth, color);
                return;
            default: break;
        }
    }
    for (int y = std::max(row, y0); y < std::min(row + height, y1); ++y)
        for (int x = column; x < column + width; ++x) splat_pixel<standard>(depths.row(y) + x, colors.row(y) + x, depth, color);
}

// A row's pixels and kinds, as the sizing of splats reads them.
struct PixelRow {
    const std::int16_t* column = nullptr;
    const std::int16_t* row = nullptr;
    const std::uint16_t* kind = nullptr;
};

// A point's splat: width | height << 2 | left << 4 | up << 6, where it starts `left` pixels left of the point's
// pixel and `up` above it; 0 where there is no point. Adaptive: it covers the box of pixels between the point
// and its right, lower and lower right neighbours on its surface (their pixels at most 3 away each way;
// farther, another surface, a hole to keep), theirs left out and its own always in, at most 3 each way and 2
// left of or above its own. So the pixels between neighbours are covered, in whichever way the target turns
// the source (a screen rolled against a cube face: the neighbours land left or above), each about once where
// the surface barely moved, the turned grid's included.
// Eight points at once, in GCC's generic vectors of 16-bit lanes (SSE2 on x86-64, NEON on ARM): the
// vectoriser left the lanes at 32 bits, with a widening and a narrowing a step.
using Lanes = std::int16_t __attribute__((vector_size(16)));
constexpr int lanes = int(sizeof(Lanes) / sizeof(std::int16_t));

template <class T>
Lanes load_lanes(const T* p) {
    static_assert(sizeof(T) == sizeof(std::int16_t));
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// a where the mask (a comparison's) is set, else b; for one point, a bool.
inline int pick(bool mask, int a, int b) { return mask ? a : b; }
inline Lanes pick(Lanes mask, Lanes a, Lanes b) { return (mask & a) | (~mask & b); }

template <class V>
struct SplatBox {
    V left, right, top, bottom;  // pixels [left, right) × [top, bottom)
};

template <class V>
[[gnu::always_inline]] inline void reach(SplatBox<V>& box, V column, V row, V q_column, V q_row, V q_kind) {
    const V dx = q_column - column, dy = q_row - row;
    const auto near = (q_kind == 1) & (dx <= 3) & (dx >= -3) & (dy <= 3) & (dy >= -3);
    // A neighbour not near counts as the point itself, which moves no edge.
    q_column = pick(near, q_column, column);
    q_row = pick(near, q_row, row);
    // Up to the neighbour's pixel, not into it, on either side.
    box.left = q_column + 1 < box.left ? q_column + 1 : box.left;
    box.right = q_column > box.right ? q_column : box.right;
    box.top = q_row + 1 < box.top ? q_row + 1 : box.top;
    box.bottom = q_row > box.bottom ? q_row : box.bottom;
}

template <class V>
[[gnu::always_inline]] inline V splat_code(SplatBox<V> box, V column, V row, V kind) {
    box.left = box.left < column - 2 ? column - 2 : box.left;
    box.top = box.top < row - 2 ? row - 2 : box.top;
    box.right = box.right > box.left + 3 ? box.left + 3 : box.right;
    box.bottom = box.bottom > box.top + 3 ? box.top + 3 : box.bottom;
    const V code = (box.right - box.left) | (box.bottom - box.top) << 2 | (column - box.left) << 4 | (row - box.top) << 6;
    return kind == 1 ? code : V{};
}

template <bool adaptive, bool has_right, bool has_below>
[[gnu::always_inline]] inline std::uint16_t extent(const PixelRow& here, const PixelRow& below, int i) {
    const int column = here.column[i], row = here.row[i];  // 0 where no point
    SplatBox<int> box{column, column + 1, row, row + 1};
    if constexpr (adaptive) {
        if constexpr (has_right) reach(box, column, row, int(here.column[i + 1]), int(here.row[i + 1]), int(here.kind[i + 1]));
        if constexpr (has_below) reach(box, column, row, int(below.column[i]), int(below.row[i]), int(below.kind[i]));
        if constexpr (has_right && has_below) reach(box, column, row, int(below.column[i + 1]), int(below.row[i + 1]), int(below.kind[i + 1]));
    }
    return std::uint16_t(splat_code(box, column, row, int(here.kind[i])));
}

// out[i, i + lanes) for points that have a right (i + lanes < sw) and a lower neighbour.
[[gnu::always_inline]] inline void extents_of_lanes(const PixelRow& here, const PixelRow& below, int i, std::uint16_t* out) {
    const Lanes column = load_lanes(here.column + i), row = load_lanes(here.row + i);
    SplatBox<Lanes> box{column, column + 1, row, row + 1};
    reach(box, column, row, load_lanes(here.column + i + 1), load_lanes(here.row + i + 1), load_lanes(here.kind + i + 1));
    reach(box, column, row, load_lanes(below.column + i), load_lanes(below.row + i), load_lanes(below.kind + i));
    reach(box, column, row, load_lanes(below.column + i + 1), load_lanes(below.row + i + 1), load_lanes(below.kind + i + 1));
    const Lanes code = splat_code(box, column, row, load_lanes(here.kind + i));
    std::memcpy(out + i, &code, sizeof code);
}

}  // namespace

template <bool adaptive>
void Reprojector::extents(const Points& here, const Points* below, int sw, std::uint16_t* out) {
    if (sw <= 0) return;
    const PixelRow row{here.column.data(), here.row.data(), here.kind.data()}, none{};
    if (!below) {
        for (int i = 0; i + 1 < sw; ++i) out[i] = extent<adaptive, true, false>(row, none, i);
        out[sw - 1] = extent<adaptive, false, false>(row, none, sw - 1);
        return;
    }
    const PixelRow next{below->column.data(), below->row.data(), below->kind.data()};
    int i = 0;
    if constexpr (adaptive)
        for (; i + lanes < sw; i += lanes) extents_of_lanes(row, next, i, out);
    for (; i + 1 < sw; ++i) out[i] = extent<adaptive, true, true>(row, next, i);
    out[sw - 1] = extent<adaptive, false, true>(row, next, sw - 1);
}

Reprojector::Counts Reprojector::draw_points(const DecodedView& source, const Projection& projection, ReprojectionTarget& target, Splat splat,
                                             std::size_t bands, const Rgba8* clear_to) {
    if (rows_.size() < bands) rows_.resize(bands);
    deferred_.resize(bands);
    for (auto& part : deferred_) {
        part.resize(bands);
        for (auto& b : part) b.clear();
    }
    const bool standard = target.spec.depth_convention == DepthConvention::standard, adaptive = splat == Splat::adaptive;
    // The depth convention and the sizing chosen once a task, as template arguments, not once a pixel.
    using Part = Counts (Reprojector::*)(std::size_t, std::size_t, const DecodedView&, const Projection&, ImageView<float>, ImageView<Rgba8>,
                                         const Rgba8*);
    const Part draw = standard ? (adaptive ? &Reprojector::draw_part<true, true> : &Reprojector::draw_part<true, false>)
                               : (adaptive ? &Reprojector::draw_part<false, true> : &Reprojector::draw_part<false, false>);
    part_counts_.resize(bands);
    pool_.parallel_for(bands, [&](std::size_t part) {
        part_counts_[part] = (this->*draw)(part, bands, source, projection, target.depth, target.color, clear_to);
    });
    const int th = target.color.height;
    pool_.parallel_for(bands, [&](std::size_t band) {
        const int y0 = part_start(band, bands, th), y1 = part_start(band + 1, bands, th);
        for (const auto& part : deferred_)
            for (const PointSplat& p : part[band])
                if (standard)
                    draw_splat<true>(target.depth, target.color, p.column, p.row, p.width, p.height, p.depth, p.color, y0, y1);
                else
                    draw_splat<false>(target.depth, target.color, p.column, p.row, p.width, p.height, p.depth, p.color, y0, y1);
    });
    Counts sum;
    for (const Counts& c : part_counts_) {
        sum.surface += c.surface;
        sum.landed += c.landed;
        sum.written += c.written;
    }
    return sum;
}

// Part `part` of the source rows is projected and splatted by one task, which owns band `part` of the
// target's rows: the same share of each, so that for a view near the target's pose most points land in the
// band of their own task and are drawn at once; any other waits, sized, with its colour, for its band's
// owner (few, for a view near the target's pose: those near a band's edge). Where two points tie exactly in depth, the first drawn
// stays: with one thread that is the first in the source's order; with more, a waiting point comes after its
// band's own, so which of two tied points shows can depend on the number of threads (never whether a pixel
// is drawn, nor its depth). Adaptive: a point's splat reaches toward its right, lower and lower right neighbours
// (splat_code()), so the task projects its rows and the one below, two rows at a time.
template <bool standard, bool adaptive>
Reprojector::Counts Reprojector::draw_part(std::size_t part, std::size_t bands, const DecodedView& source, const Projection& projection,
                                                ImageView<float> depths, ImageView<Rgba8> colors, const Rgba8* clear_to) {
    const int sw = source.depth.width(), sh = source.depth.height(), th = colors.height;
    const int y0 = part_start(part, bands, sh), y1 = part_start(part + 1, bands, sh);
    const int own_top = part_start(part, bands, th), own_end = part_start(part + 1, bands, th);
    // Clearing, the band's rows [own_top, clear_end) are clear: each row is cleared when a point first reaches
    // it (a few rows ahead), so it is still in cache when the points are drawn; what no point reached, at the end.
    int clear_end = clear_to ? own_top : own_end;
    auto clear_until = [&](int end) {
        constexpr float far = standard ? 1.0f : 0.0f;  // codec::far_depth
        for (end = std::min(end, own_end); clear_end < end; ++clear_end) {
            std::fill_n(colors.row(clear_end), colors.width, *clear_to);
            std::fill_n(depths.row(clear_end), depths.width, far);
        }
    };
    if (y0 >= y1) {
        clear_until(own_end);
        return {};
    }
    PartRows& rows = rows_[part];
    rows.here.resize(std::size_t(sw), false);
    rows.below.resize(std::size_t(sw), false);
    rows.extents.resize(std::size_t(sw));
    Points* here = &rows.here;
    Points* below = &rows.below;
    std::uint16_t* const extent = rows.extents.data();
    auto& waiting = deferred_[part];
    const ImageView<const float> source_depth = source.depth.view();
    auto& scratch = scratch_[part];
    std::size_t surface_here = projection.project_row(source_depth, y0, *here, 0, scratch), in = 0, written = 0;
    for (int y = y0; y < y1; ++y) {
        const bool has_below = adaptive && y + 1 < sh;  // the next part's first row, too
        if (y + 1 < y1 || has_below) {
            const std::size_t s = projection.project_row(source_depth, y + 1, *below, 0, scratch);
            if (y + 1 < y1) surface_here += s;
        }
        extents<adaptive>(*here, has_below ? below : nullptr, sw, extent);
        const Rgba8* source_colors = source.color.view().row(y);
        const std::int16_t* columns = here->column.data();
        const std::int16_t* rows_of = here->row.data();
        const float* depth = here->depth.data();
        for (int x = 0; x < sw; ++x) {
            const int e = extent[x];
            if (e == 0) continue;
            ++in;
            const int width = e & 3, height = e >> 2 & 3, column = columns[x] - (e >> 4 & 3), row = rows_of[x] - (e >> 6);
            written += std::size_t(width * height);
            const Rgba8 color = source_colors[x];
            if (row >= own_top && row + height <= own_end) {
                if (row + height > clear_end) clear_until(row + height + 2);
                draw_splat<standard>(depths, colors, column, row, width, height, depth[x], color, own_top, own_end);
                continue;
            }
            const PointSplat record{std::uint16_t(column), std::uint16_t(width), std::uint16_t(row), std::uint16_t(height), depth[x], color};
            for (std::size_t b = band_of_row_[std::size_t(row)]; b <= band_of_row_[std::size_t(row + height - 1)]; ++b) waiting[b].push_back(record);
        }
        std::swap(here, below);
    }
    clear_until(own_end);
    return {surface_here, in, written};
}

void Reprojector::Points::resize(std::size_t n, bool mesh) {
    x.resize(n);
    y.resize(n);
    column.resize(mesh ? 0 : n);
    row.resize(mesh ? 0 : n);
    depth.resize(n);
    w.resize(mesh ? n : 0);
    kind.resize(n);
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
        const auto& kind = points_.kind;
        if (kind[i] == 0 || kind[j] == 0 || kind[k] == 0) return kind[i] || kind[j] || kind[k] ? cut : std::uint8_t(0);
        if (!holes) return drawn_bit;
        const auto& w = points_.w;
        const float lo = std::min({w[i], w[j], w[k]}), hi = std::max({w[i], w[j], w[k]});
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
                    if (points_.kind[i]) {
                        top = std::min(top, points_.y[i]);
                        bottom = std::max(bottom, points_.y[i]);
                    }
                if (bottom < 0 || top >= float(th)) continue;
                for (std::size_t b = band_of(int(top)); b <= band_of(int(bottom)); ++b) mine[b].push_back(std::uint32_t(tl));
            }
    });
    pool_.parallel_for(bands, [&](std::size_t band) {
        const int y0 = part_start(band, bands, th), y1 = part_start(band + 1, bands, th);
        auto corner = [&](std::size_t i) { return RasterCorner{points_.x[i], points_.y[i], points_.depth[i], source.color.data()[i]}; };
        for (const auto& chunk : buckets_)
            for (std::uint32_t tl : chunk[band]) {
                const std::size_t tr = tl + 1, bl = tl + std::size_t(sw), br = bl + 1;
                const std::uint8_t which = sizes_[tl];
                if (which & first) rasterise(corner(tl), corner(tr), corner(bl), target, y0, y1);
                if (which & second) rasterise(corner(tr), corner(br), corner(bl), target, y0, y1);
                if (which & cut)
                    for (const std::size_t i : {std::size_t(tl), tr, bl, br}) {
                        const int x = int(points_.x[i]), y = int(points_.y[i]);
                        if (points_.kind[i] != 1 || y < y0 || y >= y1) continue;
                        float& depth = target.depth.at(x, y);
                        if (nearer(points_.depth[i], depth, target.spec.depth_convention)) {
                            depth = points_.depth[i];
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
