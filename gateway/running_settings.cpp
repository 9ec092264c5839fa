#include "gateway/running_settings.hpp"

namespace hrr::gateway {

RunningSettings running_settings_of(const config::ClusterConfig& c) {
    return {c.codecs, c.views, c.scene, c.display.eye_separation_m, c.gateway.tiles, {}};
}

config::ClusterConfig with_settings(config::ClusterConfig c, const RunningSettings& s) {
    c.codecs = s.codecs;
    c.views = s.views;
    c.scene = s.scene;
    c.display.eye_separation_m = s.eye_separation_m;
    c.gateway.tiles = s.tiles;
    return c;
}

}  // namespace hrr::gateway
