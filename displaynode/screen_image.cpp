#include "displaynode/screen_image.hpp"

#include <algorithm>

namespace hrr::displaynode {

void draw_asis(const DecodedView* view, ImageView<Rgba8> out, Rgba8 background) {
    if (!view || view->color.width() == 0 || view->color.height() == 0) {
        for (int y = 0; y < out.height; ++y) std::fill_n(out.row(y), out.width, background);
        return;
    }
    scale_nearest(view->color.view(), out);
}

void scale_nearest(ImageView<const Rgba8> src, ImageView<Rgba8> out) {
    if (src.width <= 0 || src.height <= 0) return;
    std::vector<int> columns(std::size_t(std::max(out.width, 0)));
    for (int x = 0; x < out.width; ++x) columns[std::size_t(x)] = int((std::int64_t(2 * x + 1) * src.width) / (2 * std::int64_t(out.width)));
    for (int y = 0; y < out.height; ++y) {
        const Rgba8* row = src.row(int((std::int64_t(2 * y + 1) * src.height) / (2 * std::int64_t(out.height))));
        Rgba8* dst = out.row(y);
        for (int x = 0; x < out.width; ++x) dst[x] = row[columns[std::size_t(x)]];
    }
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
