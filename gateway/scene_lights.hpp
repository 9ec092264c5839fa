#pragma once
// CONFIG.md §3 `scene.lights` as LIGHTS messages (PROTOCOL.md: positions in room coordinates, so every
// view of a request is lit alike): "head" sends one point light at the eyes' midpoint before every
// request whose eyes moved; a list is sent after HELLO and after each change. No I/O.

#include <optional>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "common/math/vec3.hpp"
#include "protocol/messages.hpp"

namespace hrr::gateway {

// The configured lights on the wire: colours as given, alpha 1, no spot, no attenuation.
protocol::Lights lights_of(const std::vector<config::LightConfig>& lights);

class SceneLights {
public:
    // A new link: the server knows no lights of ours yet.
    void link_up() { sent_.reset(); }
    // What goes out before a request planned for eyes at `eyes_middle`, if anything.
    std::optional<protocol::Lights> before_request(const std::optional<std::vector<config::LightConfig>>& lights, const math::Vec3& eyes_middle);

private:
    std::optional<protocol::Lights> sent_;  // what the server has of ours on this link
};

}  // namespace hrr::gateway
