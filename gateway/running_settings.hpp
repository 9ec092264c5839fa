#pragma once
// The settings that may change while the gateway runs (CONFIG.md §1 and §5): `codecs`, `views`, `scene`,
// `display.eye_separation_m` and `gateway.tiles`. SIGHUP reloads exactly these, POST /settings takes
// exactly these and GET /settings shows them; everything else of the config is fixed at start.
// The one list: the JSON pointers below and the value's members name the same settings.

#include <array>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"

namespace hrr::gateway {

inline constexpr std::array<const char*, 5> run_time_settings{"/codecs", "/views", "/scene", "/display/eye_separation_m", "/gateway/tiles"};

// "codecs, views, scene, display.eye_separation_m, gateway.tiles": for refusals and usage texts.
inline std::string run_time_setting_names() {
    std::string names;
    for (const char* pointer : run_time_settings) {
        std::string name = std::string(pointer).substr(1);
        for (char& c : name)
            if (c == '/') c = '.';
        names += (names.empty() ? "" : ", ") + name;
    }
    return names;
}

struct RunningSettings {
    config::CodecConfig codecs;
    config::ViewsConfig views;
    config::SceneConfig scene;
    double eye_separation_m = 0.065;
    config::TileHandling tiles = config::TileHandling::forward;
    // Not a setting: the JSON pointers a POST /settings named ("/scene/to_room", "/scene/parameters/clip_plane",
    // …), for what CONFIG.md ties to being named rather than changed (§4a: any POST naming scene.to_room
    // resets navigation; a parameter named wins over the wand's value). Empty at start and for SIGHUP.
    std::vector<std::string> named;
};

RunningSettings running_settings_of(const config::ClusterConfig& config);
// The config as it runs: `config` with `settings` in place of its run-time settings.
config::ClusterConfig with_settings(config::ClusterConfig config, const RunningSettings& settings);

}  // namespace hrr::gateway
