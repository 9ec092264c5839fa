#include "displaynode/reproject/screen_drawing.hpp"

#include <algorithm>
#include <vector>

#include "protocol/codec/depth_levels.hpp"

namespace hrr::displaynode {

namespace {

// The source pixel nearest to each output pixel's centre: fn(output row, source row, source column of each x).
template <class RowFn>
void nearest_rows(int src_width, int src_height, int out_width, int out_height, RowFn&& fn) {
    if (src_width <= 0 || src_height <= 0) return;
    std::vector<int> columns(std::size_t(std::max(out_width, 0)));
    for (int x = 0; x < out_width; ++x) columns[std::size_t(x)] = int((std::int64_t(2 * x + 1) * src_width) / (2 * std::int64_t(out_width)));
    for (int y = 0; y < out_height; ++y) fn(y, int((std::int64_t(2 * y + 1) * src_height) / (2 * std::int64_t(out_height))), columns);
}

}  // namespace

void draw_asis(const DecodedView* view, ImageView<Rgba8> out, Rgba8 background) {
    if (!view || view->color.width() == 0 || view->color.height() == 0) {
        for (int y = 0; y < out.height; ++y) std::fill_n(out.row(y), out.width, background);
        return;
    }
    const bool has_depth = view->depth.width() == view->color.width() && view->depth.height() == view->color.height();
    if (!has_depth) return scale_nearest(view->color.view(), out);
    // CONFIG.md §2: the remote image's background is transparent; the screen shows display.background there.
    const auto convention = view->view.spec.depth_convention;
    const auto color = view->color.view();
    const auto depth = view->depth.view();
    nearest_rows(color.width, color.height, out.width, out.height, [&](int y, int sy, const std::vector<int>& columns) {
        const Rgba8* c = color.row(sy);
        const float* d = depth.row(sy);
        Rgba8* dst = out.row(y);
        for (int x = 0; x < out.width; ++x) {
            const int sx = columns[std::size_t(x)];
            dst[x] = protocol::codec::is_background(d[sx], convention) ? background : c[sx];
        }
    });
}

void scale_nearest(ImageView<const Rgba8> src, ImageView<Rgba8> out) {
    if (src.width == out.width && src.height == out.height) {  // views.scale 1: the rows as they are
        for (int y = 0; y < out.height; ++y) std::copy_n(src.row(y), src.width, out.row(y));
        return;
    }
    nearest_rows(src.width, src.height, out.width, out.height, [&](int y, int sy, const std::vector<int>& columns) {
        const Rgba8* row = src.row(sy);
        Rgba8* dst = out.row(y);
        for (int x = 0; x < out.width; ++x) dst[x] = row[columns[std::size_t(x)]];
    });
}

void draw_side_by_side(const DecodedView* left, const DecodedView* right, ImageView<Rgba8> out, Rgba8 background) {
    const int half = out.width / 2;
    draw_asis(left, out.sub(0, 0, half, out.height), background);
    draw_asis(right, out.sub(half, 0, out.width - half, out.height), background);
}

void draw_link_down_mark(ImageView<Rgba8> out) {
    const int size = std::min({std::max(8, out.height / 32), out.width, out.height});
    const int margin = std::min(size / 2, std::max(0, std::min(out.width, out.height) - size));
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const bool border = x < 2 || y < 2 || x >= size - 2 || y >= size - 2;
            out.at(margin + x, margin + y) = border ? Rgba8{255, 255, 255, 255} : Rgba8{220, 30, 30, 255};
        }
}

}  // namespace hrr::displaynode
