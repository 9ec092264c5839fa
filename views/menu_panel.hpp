#pragma once
// The wand's menu panel (CONFIG.md §4a) as the gateway and every node see it: where it is placed when it
// opens (before the head, upright, facing it, then fixed in the room while it stays open), how its entries
// lie on it (one column of rows), and where the wand's ray meets it. Geometry only: the gateway decides
// which entry the ray selects and the trigger activates (gateway/wand_menu.hpp), the nodes draw it
// (displaynode/menu/), both from these numbers.
//
// Panel coordinates: metres, origin at the panel's centre, x right and y up as the user sees it, +z
// toward the user (its front face).

#include <array>
#include <cstddef>
#include <optional>

#include "common/math/mat4.hpp"
#include "common/math/vec3.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::views {

struct MenuPanel {
    static constexpr double width_m = 0.42;
    static constexpr double row_m = 0.04;      // an entry's height
    static constexpr double margin_m = 0.012;  // around the column, and a title row above it
    static constexpr double ahead_m = 0.55;    // before the eyes' midpoint when it opens
    static constexpr double below_m = 0.12;    // and below it: the user sees the data over it
    static constexpr std::size_t max_entries = protocol::cluster::max_menu_entries;

    // Panel → room for a menu opened with the head at `head_to_room` (the eyes' midpoint `eyes`): ahead_m
    // along where the head looks, levelled (a head looking straight up or down faces it along its own up
    // instead), below_m down, facing the eyes.
    static math::Mat4 placed_for(const math::Mat4& head_to_room, const math::Vec3& eyes);
    static double height_m(std::size_t entries);
    // Entry `index` of `entries` as [x0, y0, x1, y1] in panel coordinates, top entry first.
    static std::array<double, 4> entry_rect(std::size_t index, std::size_t entries);
    // Where the ray from the pointer's tip along its −z meets the panel's front, in panel coordinates
    // (x, y): only ahead of the tip, from the front, and on the panel.
    static std::optional<std::array<double, 2>> ray_hit(const math::Mat4& panel_to_room, const math::Mat4& pointer_to_room,
                                                        std::size_t entries);
    // The entry at (x, y) in panel coordinates, if any.
    static std::optional<std::size_t> entry_at(const std::array<double, 2>& at, std::size_t entries);
};

}  // namespace hrr::views
