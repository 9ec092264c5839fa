#pragma once
// What the wand's menu offers (CONFIG.md §4a), made from what the gateway knows at the tick: play or
// pause, the previous and next timestep, each variant the remote announced, each of its parameters
// (a toggle, a value down and up by a tenth of its range, the next choice, a plane cleared), the layout,
// a lossless refresh, navigation reset, and closing the menu. Each entry's action is one of POST
// /actions' (§5) or names the setting it changes, so the menu reaches nothing an operator's POST
// could not. No I/O: the gateway performs the action (GatewayCore).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "protocol/messages.hpp"

namespace hrr::gateway {

struct MenuItem {
    std::string label;
    // "play", "pause", "next", "previous", "refresh", "reset_navigation" (as POST /actions), "close",
    // "layout", "page" (the next page of variants and parameters), "variant:<name>",
    // "parameter:<name>:<toggle|down|up|next|clear>".
    std::string action;
    bool toggle = false;
    bool on = false;
};

struct MenuSources {
    bool playing = false;
    std::int32_t timestep = 0;  // the one asked for (or the remote's, for −1)
    std::uint32_t timestep_count = 1;
    std::vector<protocol::VariantInfo> variants;      // as announced, visibility as the settings ask
    std::vector<protocol::ParameterInfo> parameters;  // values as the server confirmed them
    config::Layout layout = config::Layout::screens;
    bool refresh = false;  // views.refresh is on
    std::size_t page = 0;  // of the variants and parameters, when they are more than a panel holds
};
// A panel of at most this many rows (0.04 m each: 0.68 m with its title), whatever the remote offers:
// the variants and parameters come a page at a time beyond it.
constexpr std::size_t max_menu_rows = 16;

// The entries, at most max_menu_rows, labels as menu_text() makes them: the fixed ones, and of the variants'
// and parameters' entries those of `page` (modulo the pages), with a "More" entry while there are more.
std::vector<MenuItem> menu_items(const MenuSources& sources);
// The title line: where the timesteps stand.
std::string menu_title(const MenuSources& sources);
// The layout after `layout`, round all five.
config::Layout next_layout(config::Layout layout);
// What "parameter:<name>:<op>" sets `info` to: a toggle flips a bool, down/up move a number by a tenth of
// its range (at least 1 for an integer), within it; next goes to the next choice (after the last, the
// first); clear puts a plane to none. Nullopt for an op the kind does not have.
std::optional<config::ParameterSetting> parameter_step(const protocol::ParameterInfo& info, std::string_view op);

}  // namespace hrr::gateway
