#pragma once
// The wand's menu as a state machine (CONFIG.md §4a), once a tick with no I/O: the `menu` button's press
// shows or hides it (with display.menu), placed before the head as it opens and fixed in the room while
// it stays open; the tracked wand's ray picks the entry it is on; the trigger's press (button 0)
// activates that entry, whose action the caller performs. The nodes draw what shown() says.

#include <optional>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "gateway/menu_items.hpp"
#include "protocol/cluster_messages.hpp"
#include "views/navigation.hpp"

namespace hrr::gateway {

class WandMenu {
public:
    // `enabled`: display.menu.
    WandMenu(const config::InteractionConfig& interaction, bool enabled);

    // One tick: the wand, the head and its eyes' midpoint, and what the menu offers now. The action
    // of the entry the trigger activated at this tick, if any.
    std::optional<std::string> tick(const views::WandState& wand, const math::Mat4& head_to_room, const math::Vec3& eyes,
                                    std::vector<MenuItem> items, std::string title);
    void close() { shown_.reset(); }
    bool open() const { return shown_.has_value(); }
    // For the tick: the menu as the nodes draw it, while it is open.
    const std::optional<protocol::cluster::MenuShown>& shown() const { return shown_; }

private:
    bool enabled_;
    std::uint32_t menu_bit_;
    std::uint32_t buttons_before_ = 0;
    std::optional<protocol::cluster::MenuShown> shown_;
    std::vector<MenuItem> items_;
};

}  // namespace hrr::gateway
