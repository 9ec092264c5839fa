// The wand's menu as a state machine (gateway/wand_menu.hpp) and what it offers (gateway/menu_items.hpp):
// the menu button shows and hides it, placed before the head as it opens and fixed while it stays; the
// ray lights an entry, the trigger's press (not its holding) activates it; display.menu false never shows
// it. The entries: every action of CONFIG.md §4a, each parameter by its kind.
#include <gtest/gtest.h>

#include "gateway/menu_items.hpp"
#include "gateway/wand_menu.hpp"
#include "common/math/camera.hpp"
#include "views/menu_panel.hpp"

using namespace hrr;
using namespace hrr::gateway;
using views::MenuPanel;

namespace {
const math::Mat4 head = math::translation(0, 1.6, 0);
const math::Vec3 eyes{0, 1.6, 0};
constexpr std::uint32_t menu_button = 1u << 3, trigger = 1u;

std::vector<MenuItem> three() { return {{"Play", "play"}, {"Next timestep", "next"}, {"Close menu", "close"}}; }

// A tracked wand 0.3 m before the panel, pointing (−z) at the middle of entry `index`.
views::WandState pointing_at(const math::Mat4& panel, std::size_t index, std::size_t count, std::uint32_t buttons) {
    const auto r = MenuPanel::entry_rect(index, count);
    const math::Vec4 on = math::transform(panel, {(r[0] + r[2]) / 2, (r[1] + r[3]) / 2, 0.3, 1});
    return {true, math::translation(on[0], on[1], on[2]), buttons, {0, 0}};
}
}  // namespace

TEST(WandMenu, TheMenuButtonShowsItBeforeTheHeadAndTheTriggerActivatesTheEntryTheRayIsOn) {
    WandMenu menu(config::InteractionConfig{}, true);
    EXPECT_FALSE(menu.tick({true, math::identity(), 0, {0, 0}}, head, eyes, three(), "t"));
    EXPECT_FALSE(menu.open()) << "hidden at start";
    EXPECT_FALSE(menu.tick({true, math::identity(), menu_button, {0, 0}}, head, eyes, three(), "t"));
    ASSERT_TRUE(menu.open());
    const math::Mat4 panel = menu.shown()->panel_to_room;
    EXPECT_EQ(panel, MenuPanel::placed_for(head, eyes));
    EXPECT_EQ(menu.shown()->entries.size(), 3u);
    EXPECT_EQ(menu.shown()->title, "t");
    // The head walks away: the panel stays where it opened.
    EXPECT_FALSE(menu.tick(pointing_at(panel, 1, 3, menu_button), math::translation(1, 1.6, 0), {1, 1.6, 0}, three(), "t"));
    EXPECT_EQ(menu.shown()->panel_to_room, panel);
    EXPECT_EQ(menu.shown()->highlighted, 1u);
    EXPECT_TRUE(menu.shown()->cursor);
    EXPECT_TRUE(menu.open()) << "the button held does not close it";
    const auto activated = menu.tick(pointing_at(panel, 1, 3, trigger), head, eyes, three(), "t");
    ASSERT_TRUE(activated);
    EXPECT_EQ(*activated, "next");
    EXPECT_FALSE(menu.tick(pointing_at(panel, 1, 3, trigger), head, eyes, three(), "t")) << "held, it activates once";
    EXPECT_FALSE(menu.tick(pointing_at(panel, 0, 3, 0), head, eyes, three(), "t"));
    EXPECT_EQ(menu.tick(pointing_at(panel, 0, 3, trigger), head, eyes, three(), "t"), std::optional<std::string>("play"));
    views::WandState lost = pointing_at(panel, 0, 3, 0);
    lost.tracked = false;
    EXPECT_FALSE(menu.tick(lost, head, eyes, three(), "t"));
    EXPECT_FALSE(menu.shown()->highlighted) << "an untracked wand points at nothing";
    lost.buttons = trigger;
    EXPECT_FALSE(menu.tick(lost, head, eyes, three(), "t"));
    EXPECT_FALSE(menu.tick({true, math::identity(), menu_button, {0, 0}}, head, eyes, three(), "t"));
    EXPECT_FALSE(menu.open()) << "the button's next press hides it";
}

TEST(WandMenu, WithDisplayMenuFalseItNeverShows) {
    WandMenu menu(config::InteractionConfig{}, false);
    menu.tick({true, math::identity(), menu_button, {0, 0}}, head, eyes, three(), "t");
    EXPECT_FALSE(menu.open());
}

TEST(MenuItems, OfferEveryActionAndEachParameterByItsKind) {
    MenuSources s;
    s.timestep = 2;
    s.timestep_count = 10;
    s.variants = {{"wheels", true}, {"frame", false}};
    protocol::ParameterInfo flag{0, 4, protocol::ParameterKind::boolean, 0, 1, {1, 0, 0, 0}, "shadows", "Shadows", ""};
    protocol::ParameterInfo iso{1, 4, protocol::ParameterKind::floating, 0, 2, {0.5, 0, 0, 0}, "iso", "Iso value", ""};
    protocol::ParameterInfo map{2, 4, protocol::ParameterKind::choice, 0, 2, {2, 0, 0, 0}, "colormap", "", "viridis\ncool\nwarm"};
    protocol::ParameterInfo cut{3, 4, protocol::ParameterKind::plane, 0, 0, {0, 0, 1, 0}, "clip_plane", "Clip plane", ""};
    s.parameters = {flag, iso, map, cut};
    s.refresh = true;
    const auto items = menu_items(s);
    std::vector<std::string> actions;
    for (const auto& i : items) actions.push_back(i.action);
    const std::vector<std::string> expected{"play", "previous", "next", "variant:wheels", "variant:frame", "parameter:shadows:toggle",
                                            "parameter:iso:down", "parameter:iso:up", "parameter:colormap:next", "parameter:clip_plane:clear",
                                            "layout", "refresh", "reset_navigation", "close"};
    EXPECT_EQ(actions, expected);
    EXPECT_TRUE(items[3].toggle && items[3].on);
    EXPECT_TRUE(items[4].toggle && !items[4].on) << "frame is hidden";
    EXPECT_EQ(items[8].label, "colormap: warm");
    EXPECT_EQ(items[10].label, "Layout: screens");
    EXPECT_EQ(menu_title(s), "Timestep 3 of 10");
    s.playing = true;
    EXPECT_EQ(menu_items(s).front().action, "pause");
    EXPECT_EQ(menu_title(s), "Timestep 3 of 10, playing");
    s.refresh = false;
    s.variants.clear();
    s.parameters.assign(20, flag);  // more than a panel holds: a page at a time, the fixed entries on every one
    std::size_t shown = 0;
    for (s.page = 0; s.page < 3; ++s.page) {
        const auto page = menu_items(s);
        EXPECT_LE(page.size(), max_menu_rows);
        EXPECT_EQ(page.back().action, "close");
        EXPECT_EQ(page[page.size() - 4].action, "page");
        for (const auto& i : page) shown += i.action == "parameter:shadows:toggle";
    }
    EXPECT_EQ(shown, 20u) << "every parameter on one of the pages";
    s.page = 3;
    EXPECT_EQ(menu_items(s)[3].label, menu_items(MenuSources{s.playing, 2, 10, {}, s.parameters, s.layout, false, 0})[3].label) << "round again";
    EXPECT_EQ(menu_items(s)[menu_items(s).size() - 4].label, "More (page 1 of 3)");

    EXPECT_EQ(parameter_step(flag, "toggle")->value[0], 0.0);
    EXPECT_NEAR(parameter_step(iso, "up")->value[0], 0.7, 1e-12);
    iso.value[0] = 0.1;
    EXPECT_EQ(parameter_step(iso, "down")->value[0], 0.0) << "within its range";
    EXPECT_EQ(parameter_step(map, "next")->value[0], 0.0) << "after the last choice, the first";
    EXPECT_EQ(parameter_step(cut, "clear")->value, (std::array<double, 4>{0, 0, 0, 0}));
    EXPECT_FALSE(parameter_step(cut, "up"));
    protocol::ParameterInfo steps{4, 5, protocol::ParameterKind::integer, 0, 4, {3, 0, 0, 0}, "level", "", ""};
    EXPECT_EQ(parameter_step(steps, "up")->value[0], 4.0) << "an integer moves by at least 1";
    EXPECT_EQ(next_layout(config::Layout::single), config::Layout::screens);
}
