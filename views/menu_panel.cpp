#include "views/menu_panel.hpp"

#include <algorithm>
#include <cmath>

namespace hrr::views {

using math::operator+;
using math::operator-;
using math::operator*;

namespace {
math::Vec3 column(const math::Mat4& m, int c) { return {math::at(m, 0, c), math::at(m, 1, c), math::at(m, 2, c)}; }
}  // namespace

math::Mat4 MenuPanel::placed_for(const math::Mat4& head_to_room, const math::Vec3& eyes) {
    const math::Vec3 up{0, 1, 0};
    math::Vec3 ahead = -1.0 * column(head_to_room, 2);
    ahead[1] = 0;
    if (!(math::norm(ahead) > 1e-3)) {  // looking straight down: the head's up points ahead; straight up: away from it
        const bool looking_up = -math::at(head_to_room, 1, 2) > 0;
        ahead = (looking_up ? -1.0 : 1.0) * column(head_to_room, 1);
        ahead[1] = 0;
    }
    if (!(math::norm(ahead) > 1e-3) || !std::isfinite(math::norm(ahead))) ahead = {0, 0, -1};
    ahead = math::unit(ahead);
    const math::Vec3 toward_user = -1.0 * ahead, right = math::cross(up, toward_user);
    const math::Vec3 centre = eyes + ahead_m * ahead - below_m * up;
    math::Mat4 m = math::identity();
    for (int r = 0; r < 3; ++r) {
        math::at(m, r, 0) = right[std::size_t(r)];
        math::at(m, r, 1) = up[std::size_t(r)];
        math::at(m, r, 2) = toward_user[std::size_t(r)];
        math::at(m, r, 3) = centre[std::size_t(r)];
    }
    return m;
}

double MenuPanel::height_m(std::size_t entries) { return 2 * margin_m + row_m * double(std::min(entries, max_entries) + 1); }

std::array<double, 4> MenuPanel::entry_rect(std::size_t index, std::size_t entries) {
    const double top = height_m(entries) / 2 - margin_m - row_m;  // below the title row
    const double y1 = top - row_m * double(index), y0 = y1 - row_m;
    return {-width_m / 2 + margin_m, y0, width_m / 2 - margin_m, y1};
}

std::optional<std::array<double, 2>> MenuPanel::ray_hit(const math::Mat4& panel_to_room, const math::Mat4& pointer_to_room,
                                                        std::size_t entries) {
    const math::Vec3 tip = column(pointer_to_room, 3), along = -1.0 * column(pointer_to_room, 2);
    const math::Vec3 normal = column(panel_to_room, 2), centre = column(panel_to_room, 3);
    const double facing = math::dot(along, normal);
    if (!(facing < -1e-6)) return std::nullopt;  // parallel to it, or from behind
    const double t = math::dot(centre - tip, normal) / facing;
    if (!(t > 0) || !std::isfinite(t)) return std::nullopt;
    const math::Vec3 hit = tip + t * along - centre;
    const std::array<double, 2> at{math::dot(hit, column(panel_to_room, 0)), math::dot(hit, column(panel_to_room, 1))};
    if (std::abs(at[0]) > width_m / 2 || std::abs(at[1]) > height_m(entries) / 2) return std::nullopt;
    return at;
}

std::optional<std::size_t> MenuPanel::entry_at(const std::array<double, 2>& at, std::size_t entries) {
    for (std::size_t i = 0; i < std::min(entries, max_entries); ++i) {
        const auto r = entry_rect(i, entries);
        if (at[0] >= r[0] && at[0] <= r[2] && at[1] >= r[1] && at[1] < r[3]) return i;
    }
    return std::nullopt;
}

}  // namespace hrr::views
