#include "gateway/status/status_json.hpp"

#include "protocol/parameter_rules.hpp"
#include "views/menu_panel.hpp"

namespace hrr::gateway {

using nlohmann::json;

namespace {
json menu_json(const std::optional<protocol::cluster::MenuShown>& menu) {
    if (!menu) return {{"open", false}};
    json entries = json::array();
    for (std::size_t i = 0; i < menu->entries.size(); ++i) {
        const auto& e = menu->entries[i];
        entries.push_back({{"label", e.label}, {"toggle", e.toggle}, {"on", e.on}, {"rect", views::MenuPanel::entry_rect(i, menu->entries.size())}});
    }
    return {{"open", true},
            {"title", menu->title},
            {"entries", entries},
            {"highlighted", menu->highlighted ? json(*menu->highlighted) : json(nullptr)},
            {"cursor", menu->cursor ? json(*menu->cursor) : json(nullptr)},
            {"panel_to_room", std::vector<double>(menu->panel_to_room.begin(), menu->panel_to_room.end())}};
}
}  // namespace

nlohmann::json status_json(const config::ClusterConfig& c, const GatewayStats& g, const std::vector<NodeCounters>& node_figures) {
    json nodes = json::array();
    for (const NodeCounters& n : node_figures) {
        json screens = json::array();
        for (const auto& s : c.screens)
            if (s.node == n.rank) screens.push_back(s.name);
        const auto& r = n.reported;
        nodes.push_back({{"rank", n.rank},
                         {"screens", screens},
                         {"tiles_sent", n.tiles_sent},
                         {"tiles_left_out", n.tiles_left_out},
                         {"tiles_resent", n.tiles_resent},
                         {"bytes_sent", n.bytes_sent},
                         {"frames_sent", n.frames_sent},
                         {"frames_dropped", n.frames_dropped},
                         {"frames_withheld", n.frames_withheld},
                         {"queue", {{"frames", n.queue_frames}, {"bytes", n.queue_bytes}}},
                         {"held", r ? json{{"frames", r->frames_held}, {"bytes", r->bytes_held}} : json(nullptr)},
                         {"local_fps", r ? json(r->local_fps) : json(nullptr)},
                         {"swaps", r ? json(r->swaps) : json(nullptr)},
                         {"presented_frame", r ? json(r->presented_frame) : json(0)},
                         {"late_swaps", r ? json(r->late_swaps) : json(nullptr)},
                         {"hole_fraction", r ? json(r->hole_fraction) : json(nullptr)}});
    }
    // Where each screen is, for the page's thumbnails laid out as the room is.
    json screens = json::array();
    for (const auto& s : c.screens)
        screens.push_back({{"name", s.name},
                           {"node", s.node},
                           {"size", s.size},
                           {"bottom_left", s.bottom_left},
                           {"bottom_right", s.bottom_right},
                           {"top_left", s.top_left}});
    json auto_codecs = nullptr;
    if (g.auto_codecs)
        auto_codecs = {{"chain", g.auto_codecs->chain},
                       {"scale", g.auto_codecs->scale},
                       {"predicted_hz", g.auto_codecs->predicted_hz},
                       {"link_bytes_per_s", g.auto_codecs->link_bytes_per_s},
                       {"reason", g.auto_codecs->reason},
                       {"switches", g.auto_codecs->switches}};
    json parameters = json::array();
    for (const protocol::ParameterInfo& p : g.parameters)
        parameters.push_back({{"id", p.parameter_id},
                              {"name", p.name},
                              {"kind", protocol::to_string(p.kind)},
                              {"min", p.min},
                              {"max", p.max},
                              {"value", p.value},
                              {"label", p.label},
                              {"choices", protocol::choice_labels(p)}});
    const NavigationFigures& n = g.navigation;
    const json navigation{{"mode", config::to_string(n.mode)},
                          {"grabbing", n.grabbing},
                          {"to_room", std::vector<double>(n.to_room.begin(), n.to_room.end())},
                          {"wand", {{"tracked", n.wand.tracked}, {"buttons", n.wand.buttons}, {"axes", n.wand.axes}}}};
    // "shown": the refresh frame (or a later one, while the scene stays still) is presented on every node.
    bool refresh_shown = g.refresh.in_force && !g.refresh.awaiting && g.refresh.frame > 0 && !node_figures.empty();
    for (const NodeCounters& n : node_figures) refresh_shown = refresh_shown && n.reported && n.reported->presented_frame >= g.refresh.frame;
    const RefreshState refresh_state = refresh_shown ? RefreshState::shown : g.refresh.in_force ? RefreshState::requested : RefreshState::idle;
    const auto optional_ms = [](const std::optional<double>& ms) { return ms ? json(*ms) : json(nullptr); };
    const json motion_to_photon = g.motion_to_photon ? json{{"p50", optional_ms(g.motion_to_photon->p50)},
                                                           {"p99", optional_ms(g.motion_to_photon->p99)},
                                                           {"samples", g.motion_to_photon->samples},
                                                           {"abandoned", g.motion_to_photon->abandoned}}
                                                     : json{{"p50", nullptr}, {"p99", nullptr}, {"samples", 0}, {"abandoned", 0}};
    return {{"uptime_s", g.uptime_s},
            {"name", c.name},
            {"layout", config::to_string(g.layout)},
            {"link",
             {{"state", to_string(g.link.state)},
              {"peer", g.link.peer},
              {"bytes_in", g.link.bytes_in},
              {"bytes_out", g.link.bytes_out},
              {"bandwidth_in_bps", {{"1s", g.bandwidth_in_bps_1s}, {"10s", g.bandwidth_in_bps_10s}}},
              {"rtt_ms", g.link.rtt_ms ? json(*g.link.rtt_ms) : json(nullptr)},
              {"connects", g.link.connects},
              {"queued_out_bytes", g.link.queued_out_bytes},
              {"failed_attempts", g.link.failed_attempts},
              {"refused", g.link.refused}}},
            {"frames",
             {{"requested", g.requested},
              {"received", g.frames.received},
              {"complete", g.frames.complete},
              {"cut_off", g.frames.cut_off},
              {"spoiled", g.spoiled},
              {"held_back", g.held_back},
              {"in_flight", g.in_flight},
              {"in_flight_limit", g.in_flight_limit},
              {"in_flight_auto", c.remote.in_flight_auto()},
              {"per_s", g.frames_per_s}}},
            {"latency_ms",
             {{"last", g.latency_ms.last}, {"mean", g.latency_ms.mean}, {"p50", g.latency_ms.p50}, {"p95", g.latency_ms.p95}, {"max", g.latency_ms.max}}},
            {"tiles",
             {{"received", g.frames.tiles},
              {"left_out", g.tiles_left_out},
              {"color", {{"coded_bytes", g.color_bytes.coded}, {"raw_bytes", g.color_bytes.raw}}},
              {"depth", {{"coded_bytes", g.depth_bytes.coded}, {"raw_bytes", g.depth_bytes.raw}}}}},
            {"tracking",
             {{"datagrams", g.tracking.datagrams}, {"dropped", g.tracking.dropped}, {"stale", g.tracking.stale}, {"foreign", g.tracking.foreign}}},
            {"navigation", navigation},
            {"parameters", parameters},
            {"playing", g.playing},
            {"refresh",
             {{"count", g.refresh.count}, {"skipped", g.refresh.skipped}, {"state", to_string(refresh_state)}, {"estimate_s", g.refresh.estimate_s}}},
            {"motion_to_photon_ms", motion_to_photon},
            {"menu", menu_json(g.menu)},
            {"guard_band", {{"fraction", g.guard_band.fraction}, {"screen_pixels", g.guard_band.screen_pixels}, {"extra_pixels", g.guard_band.extra_pixels}}},
            {"codecs_auto", auto_codecs},
            {"nodes", nodes},
            {"screens", screens}};
}

}  // namespace hrr::gateway
