#include "gateway/scene_lights.hpp"

namespace hrr::gateway {

protocol::Lights lights_of(const std::vector<config::LightConfig>& lights) {
    protocol::Lights out;
    for (const config::LightConfig& c : lights) {
        protocol::Light l;
        l.enabled = true;
        for (std::size_t i = 0; i < 4; ++i) l.position[i] = float(c.position[i]);
        l.ambient = {float(c.ambient[0]), float(c.ambient[1]), float(c.ambient[2]), 1.0f};
        l.diffuse = {float(c.diffuse[0]), float(c.diffuse[1]), float(c.diffuse[2]), 1.0f};
        l.specular = {float(c.specular[0]), float(c.specular[1]), float(c.specular[2]), 1.0f};
        out.lights.push_back(l);
    }
    return out;
}

std::optional<protocol::Lights> SceneLights::before_request(const std::optional<std::vector<config::LightConfig>>& lights,
                                                            const math::Vec3& eyes_middle) {
    // "head" is the same light as a list holding one at the eyes: only what differs from the last sent goes out.
    const protocol::Lights wanted = lights ? lights_of(*lights) : protocol::Lights{{protocol::point_light_at(eyes_middle)}};
    if (sent_ && *sent_ == wanted) return std::nullopt;
    sent_ = wanted;
    return wanted;
}

}  // namespace hrr::gateway
