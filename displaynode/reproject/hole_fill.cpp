#include "displaynode/reproject/hole_fill.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "protocol/codec/depth_levels.hpp"
#include "views/depth_convention.hpp"

namespace hrr::displaynode {

namespace codec = protocol::codec;

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;

// Rows [first, end) of part `i` of `parts` over `rows`: each pass runs a band of rows a task.
int part_start(std::size_t i, std::size_t parts, int rows) { return int(i * std::size_t(rows) / parts); }

Mat3 times(const Mat3& a, const Mat3& b) {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
    return r;
}

// What a view's projection·view·model does to directions (points at infinity): their clip x, y and w.
// Nullopt when it has no perspective divide (orthographic: w does not depend on the direction) or is not finite.
std::optional<Mat3> directions_to_clip(const protocol::ViewSpec& s) {
    const math::Mat4 pvm = math::multiply(s.projection, math::multiply(s.view, s.model));
    if (!math::all_finite(pvm)) return std::nullopt;
    Mat3 m{};
    constexpr int rows[3] = {0, 1, 3};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = math::at(pvm, rows[r], c);
    if (m[2][0] == 0 && m[2][1] == 0 && m[2][2] == 0) return std::nullopt;
    return m;
}

// The inverse, or nullopt when singular up to rounding (judged against the rows' sizes, free of units).
std::optional<Mat3> inverse(const Mat3& m) {
    const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1], c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2],
                 c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    double scale = 1;
    for (const auto& row : m) scale *= std::sqrt(row[0] * row[0] + row[1] * row[1] + row[2] * row[2]);
    if (!std::isfinite(det) || !(std::abs(det) > 1e-12 * scale)) return std::nullopt;
    Mat3 r{};
    r[0] = {c00 / det, (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det, (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det};
    r[1] = {c01 / det, (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det, (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det};
    r[2] = {c02 / det, (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det, (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det};
    return r;
}

// A target pixel's direction as a source view sees it: target (column, row, 1) → homogeneous source window
// (x·w, y·w, w), w > 0 in front of the source. Pixel centres on both sides, rows top down, as the reprojection has them.
struct DirectionMap {
    Mat3 to_source;
    const DecodedView* source;
};

std::optional<DirectionMap> direction_map(const Mat3& target_inverse, int tw, int th, const DecodedView& source) {
    const protocol::ViewSpec& s = source.view.spec;
    if (source.depth.width() != int(s.width) || source.depth.height() != int(s.height) || s.width == 0 || s.height == 0) return std::nullopt;
    const auto clip = directions_to_clip(s);
    if (!clip) return std::nullopt;
    const Mat3 pixel_to_ndc{{{2.0 / tw, 0, 1.0 / tw - 1}, {0, -2.0 / th, 1 - 1.0 / th}, {0, 0, 1}}};
    const double sw = s.width, sh = s.height;
    const Mat3 clip_to_window{{{0.5 * sw, 0, 0.5 * sw}, {0, -0.5 * sh, 0.5 * sh}, {0, 0, 1}}};
    return DirectionMap{times(clip_to_window, times(*clip, times(target_inverse, pixel_to_ndc))), &source};
}

// Where the direction of target pixel (x, y) falls in the source's window; nullopt behind it.
std::optional<std::array<double, 2>> in_source(const DirectionMap& map, int x, int y) {
    const auto& g = map.to_source;
    const double w = g[2][0] * x + g[2][1] * y + g[2][2];
    if (!(w > 0)) return std::nullopt;
    return std::array<double, 2>{(g[0][0] * x + g[0][1] * y + g[0][2]) / w, (g[1][0] * x + g[1][1] * y + g[1][2]) / w};
}

// Did this source see background in the direction of target pixel (x, y)?
bool sees_background(const DirectionMap& map, int x, int y) {
    const auto at = in_source(map, x, y);
    const auto& depth = map.source->depth;
    if (!at || !((*at)[0] >= 0 && (*at)[0] < depth.width() && (*at)[1] >= 0 && (*at)[1] < depth.height())) return false;
    return codec::is_background(depth.at(int((*at)[0]), int((*at)[1])), map.source->view.spec.depth_convention);
}

// How far from its direction, in an older source's pixels, a surface of it may land in a target whose eye is
// elsewhere: the parallax of its nearest surface. In the source's eye coordinates, with the target's eye at E
// and the nearest surface at depth z, a point moves by at most (f + half the view) · |E| / (z − |E|) pixels
// (f the focal length in pixels: sideways moves; half the view: moves along the axis, which scale the image
// about its centre), and 2 pixels more for the splats and triangles at a crop's edge. Nullopt where no bound
// holds (the target's eye as near as the nearest surface, matrices not finite or singular): all of the view.
std::optional<double> parallax_margin(const DecodedView& v, const protocol::ViewSpec& target, ThreadPool& pool) {
    const protocol::ViewSpec& s = v.view.spec;
    const auto to_eye = math::multiply(s.view, s.model);
    const auto target_back = math::inverse(math::multiply(target.view, target.model));
    const auto back = math::inverse(s.projection);
    if (!target_back || !back || !math::all_finite(to_eye)) return std::nullopt;
    const math::Vec4 e = math::transform(math::multiply(to_eye, *target_back), {0, 0, 0, 1});
    if (!(std::abs(e[3]) > 0)) return std::nullopt;
    const double baseline = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / std::abs(e[3]);
    // The nearest surface: the extreme window depth of the source's surface pixels (nearer is smaller in the
    // standard convention, larger in the reversed), by rows on the pool.
    const bool reversed = s.depth_convention == protocol::DepthConvention::reversed;
    const int h = v.depth.height(), w = v.depth.width();
    const std::size_t parts = std::min<std::size_t>(pool.parallelism(), std::size_t(std::max(h, 1)));
    std::vector<float> nearest(parts, reversed ? -HUGE_VALF : HUGE_VALF);
    pool.parallel_for(parts, [&](std::size_t part) {
        float n = nearest[part];
        for (int y = part_start(part, parts, h); y < part_start(part + 1, parts, h); ++y) {
            const float* row = v.depth.view().row(y);
            for (int x = 0; x < w; ++x)
                if (!codec::is_background(row[x], s.depth_convention)) n = reversed ? std::max(n, row[x]) : std::min(n, row[x]);
        }
        nearest[part] = n;
    });
    float window = reversed ? -HUGE_VALF : HUGE_VALF;
    for (float n : nearest) window = reversed ? std::max(window, n) : std::min(window, n);
    if (!std::isfinite(window)) return 0.0;  // no surface: nothing to draw
    const views::WindowToNdc to_ndc = views::window_to_ndc(s.depth_range);
    const math::Vec4 p = math::transform(*back, {0, 0, to_ndc.scale * window + to_ndc.offset, 1});
    const double z = std::abs(p[3]) > 0 ? -p[2] / p[3] : 0;  // the eye looks down −z
    if (!(z > baseline)) return std::nullopt;
    const double f = 0.5 * std::max(std::abs(math::at(s.projection, 0, 0)) * w, std::abs(math::at(s.projection, 1, 1)) * h);
    const double shift = (f + 0.5 * std::max(w, h)) * baseline / (z - baseline) + 2;
    return std::isfinite(shift) ? std::optional<double>(shift) : std::nullopt;
}

// The source pixels an older view may fill holes from: the box of the holes' directions in it, grown by its
// parallax margin each way.
struct SourceBox {
    double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
    void add(const std::array<double, 2>& at, double margin, double w, double h) {
        if (!(at[0] >= -margin && at[0] < w + margin && at[1] >= -margin && at[1] < h + margin)) return;
        x0 = std::min(x0, at[0]), x1 = std::max(x1, at[0]), y0 = std::min(y0, at[1]), y1 = std::max(y1, at[1]);
    }
    void add(const SourceBox& b) { x0 = std::min(x0, b.x0), x1 = std::max(x1, b.x1), y0 = std::min(y0, b.y0), y1 = std::max(y1, b.y1); }
    bool empty() const { return !(x0 <= x1); }
};

// The source's pixels [x0, x1) × [y0, y1) as a view of their own: the projection narrowed to them (its x and y
// rows scaled and shifted in clip space), so that every pixel keeps its ray and its depth.
void crop(const DecodedView& source, int x0, int y0, int x1, int y1, DecodedView& out) {
    const protocol::ViewSpec& s = source.view.spec;
    out.view = source.view;
    out.view.spec.width = std::uint16_t(x1 - x0);
    out.view.spec.height = std::uint16_t(y1 - y0);
    const double left = 2.0 * x0 / s.width - 1, right = 2.0 * x1 / s.width - 1;
    const double top = 1 - 2.0 * y0 / s.height, bottom = 1 - 2.0 * y1 / s.height;
    math::Mat4& p = out.view.spec.projection;
    for (int c = 0; c < 4; ++c) {
        const double w = math::at(s.projection, 3, c);
        math::at(p, 0, c) = (2 * math::at(s.projection, 0, c) - (left + right) * w) / (right - left);
        math::at(p, 1, c) = (2 * math::at(s.projection, 1, c) - (top + bottom) * w) / (top - bottom);
    }
    const int w = x1 - x0, h = y1 - y0;
    if (out.color.width() != w || out.color.height() != h) out.color = Image<Rgba8>(w, h), out.depth = Image<float>(w, h);
    for (int y = 0; y < h; ++y) {
        std::copy_n(source.color.view().row(y0 + y) + x0, w, out.color.view().row(y));
        std::copy_n(source.depth.view().row(y0 + y) + x0, w, out.depth.view().row(y));
    }
}

}  // namespace

HoleFill HoleFiller::fill(ReprojectionTarget& target, std::span<const DecodedView* const> newest, std::span<const DecodedView* const> older,
                          Splat splat) {
    const int tw = target.color.width, th = target.color.height;
    if (older.empty() || newest.empty() || tw <= 0 || th <= 0 || target.depth.width != tw || target.depth.height != th) return {};
    const auto target_clip = directions_to_clip(target.spec);
    const auto target_inverse = target_clip ? inverse(*target_clip) : std::nullopt;
    if (!target_inverse) return {};
    std::vector<DirectionMap> maps;
    for (const DecodedView* v : newest) {
        auto map = direction_map(*target_inverse, tw, th, *v);
        if (!map) return {};  // a view whose background cannot be told: filling could bring back what it removed
        maps.push_back(*map);
    }
    const auto convention = target.spec.depth_convention;
    holes_.resize(std::size_t(tw) * std::size_t(th));
    const std::size_t parts = std::min<std::size_t>(pool_.parallelism(), std::size_t(th));
    std::vector<std::size_t> counts(parts, 0);
    pool_.parallel_for(parts, [&](std::size_t part) {
        std::size_t n = 0;
        for (int y = part_start(part, parts, th); y < part_start(part + 1, parts, th); ++y) {
            const float* depth = target.depth.row(y);
            std::uint8_t* holes = holes_.data() + std::size_t(y) * std::size_t(tw);
            for (int x = 0; x < tw; ++x) {
                bool hole = codec::is_background(depth[x], convention);
                for (std::size_t i = 0; hole && i < maps.size(); ++i) hole = !sees_background(maps[i], x, y);
                holes[x] = hole;
                n += hole;
            }
        }
        counts[part] = n;
    });
    HoleFill result;
    for (std::size_t n : counts) result.holes += n;
    if (result.holes == 0) return result;  // a tick without holes scans no older view

    // Of the older views, the part near the holes' directions, by its parallax margin, is drawn (a cube
    // layout's faces away from the holes not at all); one without a map or a bound on its parallax, whole.
    std::vector<std::optional<DirectionMap>> older_maps;
    std::vector<double> margins;  // in the older view's pixels; infinite: the whole view
    for (const DecodedView* v : older) {
        older_maps.push_back(direction_map(*target_inverse, tw, th, *v));
        const auto margin = older_maps.back() ? parallax_margin(*v, target.spec, pool_) : std::nullopt;
        margins.push_back(margin ? *margin : HUGE_VAL);
    }
    std::vector<std::vector<SourceBox>> boxes(parts, std::vector<SourceBox>(older.size()));  // per part, per older view
    pool_.parallel_for(parts, [&](std::size_t part) {
        std::vector<SourceBox>& box = boxes[part];
        for (int y = part_start(part, parts, th); y < part_start(part + 1, parts, th); ++y) {
            const std::uint8_t* holes = holes_.data() + std::size_t(y) * std::size_t(tw);
            for (int x = 0; x < tw; ++x)
                if (holes[x])
                    for (std::size_t i = 0; i < older_maps.size(); ++i)
                        if (std::isfinite(margins[i]))
                            if (const auto at = in_source(*older_maps[i], x, y))
                                box[i].add(*at, margins[i], older[i]->depth.width(), older[i]->depth.height());
        }
    });

    // `mesh` fills with what the older frame saw only (as `mesh-holes`): its triangles stretched across depth
    // edges are guesses at what neither frame saw, and in another frame's holes they put surface where the
    // truth mostly has none (walls_bench's "surface where none is").
    const Splat older_splat = splat == Splat::mesh ? Splat::mesh_holes : splat;
    if (color_.width() != tw || color_.height() != th) color_ = Image<Rgba8>(tw, th), depth_ = Image<float>(tw, th);
    ReprojectionTarget drawn{color_.view(), depth_.view(), target.spec};
    clear_target(drawn, Rgba8{0, 0, 0, 0}, &pool_);
    for (std::size_t i = 0; i < older.size(); ++i) {
        SourceBox box;
        for (const auto& part : boxes) box.add(part[i]);
        const DecodedView& v = *older[i];
        const int w = v.color.width(), h = v.color.height();
        const double m = margins[i];
        const bool croppable = std::isfinite(m) && v.depth.width() == w && v.depth.height() == h && int(v.view.spec.width) == w &&
                               int(v.view.spec.height) == h;
        if (croppable && box.empty()) continue;
        const int x0 = croppable ? int(std::clamp(std::floor(box.x0 - m), 0.0, double(w))) : 0;
        const int x1 = croppable ? int(std::clamp(std::ceil(box.x1 + m) + 1, 0.0, double(w))) : w;
        const int y0 = croppable ? int(std::clamp(std::floor(box.y0 - m), 0.0, double(h))) : 0;
        const int y1 = croppable ? int(std::clamp(std::ceil(box.y1 + m) + 1, 0.0, double(h))) : h;
        if (x1 <= x0 || y1 <= y0) continue;
        ++result.views_drawn;
        result.source_pixels += std::size_t(x1 - x0) * std::size_t(y1 - y0);
        if (x1 - x0 == w && y1 - y0 == h) {
            reprojector_.reproject(v, drawn, older_splat);
            continue;
        }
        crop(v, x0, y0, x1, y1, cropped_);
        reprojector_.reproject(cropped_, drawn, older_splat);
    }
    pool_.parallel_for(parts, [&](std::size_t part) {
        std::size_t n = 0;
        for (int y = part_start(part, parts, th); y < part_start(part + 1, parts, th); ++y) {
            const std::uint8_t* holes = holes_.data() + std::size_t(y) * std::size_t(tw);
            const float* from_depth = depth_.view().row(y);
            const Rgba8* from_color = color_.view().row(y);
            float* depth = target.depth.row(y);
            Rgba8* color = target.color.row(y);
            for (int x = 0; x < tw; ++x)
                if (holes[x] && !codec::is_background(from_depth[x], convention)) {
                    depth[x] = from_depth[x];
                    color[x] = from_color[x];
                    ++n;
                }
        }
        counts[part] = n;
    });
    for (std::size_t n : counts) result.filled += n;
    return result;
}

}  // namespace hrr::displaynode
