#include "gateway/wand_menu.hpp"

#include "views/menu_panel.hpp"

namespace hrr::gateway {

using views::MenuPanel;

WandMenu::WandMenu(const config::InteractionConfig& interaction, bool enabled)
    : enabled_(enabled), menu_bit_(1u << interaction.menu_button) {}

std::optional<std::string> WandMenu::tick(const views::WandState& wand, const math::Mat4& head_to_room, const math::Vec3& eyes,
                                          std::vector<MenuItem> items, std::string title) {
    const std::uint32_t pressed = wand.buttons & ~buttons_before_;
    buttons_before_ = wand.buttons;
    if (!enabled_) return std::nullopt;
    if (pressed & menu_bit_) {
        if (shown_) shown_.reset();
        else shown_ = protocol::cluster::MenuShown{MenuPanel::placed_for(head_to_room, eyes), {}, {}, {}, {}};
    }
    if (!shown_) return std::nullopt;
    items_ = std::move(items);
    shown_->title = std::move(title);
    shown_->entries.clear();
    for (const MenuItem& item : items_) shown_->entries.push_back({item.label, item.toggle, item.on});
    shown_->cursor.reset();
    shown_->highlighted.reset();
    if (wand.tracked) {
        shown_->cursor = MenuPanel::ray_hit(shown_->panel_to_room, wand.pointer_to_room, items_.size());
        if (shown_->cursor) shown_->highlighted = MenuPanel::entry_at(*shown_->cursor, items_.size());
    }
    if ((pressed & 1u) && shown_->highlighted) return items_[*shown_->highlighted].action;
    return std::nullopt;
}

}  // namespace hrr::gateway
