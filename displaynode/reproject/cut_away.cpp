#include "displaynode/reproject/cut_away.hpp"

#include <algorithm>
#include <atomic>

#include "protocol/codec/depth_levels.hpp"
#include "views/depth_convention.hpp"

namespace hrr::displaynode {

std::uint64_t hide_cut_away(ReprojectionTarget& target, const RoomPlane& plane, Rgba8 background, ThreadPool* pool) {
    if (plane[0] == 0 && plane[1] == 0 && plane[2] == 0) return 0;
    const protocol::ViewSpec& spec = target.spec;
    const auto to_room = math::inverse(math::multiply(spec.projection, spec.view));
    if (!to_room) return 0;
    std::array<double, 4> p{};  // the plane in NDC: its sign at (x, y, z, 1) is the room point's, for points before the eye
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) p[std::size_t(col)] += plane[std::size_t(row)] * math::at(*to_room, row, col);
    const float far = protocol::codec::far_depth(spec.depth_convention);
    const views::WindowToNdc z_of = views::window_to_ndc(spec.depth_range);
    const int width = target.color.width, height = target.color.height;
    // Bands of rows, one task each: a pixel's test is a few multiply-adds.
    constexpr int band = 32;
    const std::size_t bands = std::size_t((height + band - 1) / band);
    std::atomic<std::uint64_t> hidden{0};
    auto rows = [&](std::size_t index) {
        std::uint64_t here = 0;
        const int y0 = int(index) * band, y1 = std::min(height, y0 + band);
        for (int y = y0; y < y1; ++y) {
            const double ny = views::ndc_y(y + 0.5, height);
            const double row_part = p[1] * ny + p[3];
            for (int x = 0; x < width; ++x) {
                float& d = target.depth.at(x, y);
                if (d == far) continue;
                const double nz = z_of.scale * d + z_of.offset;
                if (p[0] * views::ndc_x(x + 0.5, width) + row_part + p[2] * nz <= 0) continue;
                d = far;
                target.color.at(x, y) = background;
                ++here;
            }
        }
        hidden += here;
    };
    if (pool) pool->parallel_for(bands, rows);
    else
        for (std::size_t i = 0; i < bands; ++i) rows(i);
    return hidden;
}

}  // namespace hrr::displaynode
