#pragma once
// What any renderer implements to act as an HRR/1 server: "render these views
// (matrices, size, depth convention) at this timestep with these lights and
// variants into RGBA + window depth". The server library does everything else.

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::remote {

struct SceneInfo {
    std::array<double, 3> center{};
    double radius = 0;
    std::uint32_t modification_count = 0;
    std::uint32_t timestep_count = 1;
    std::vector<std::pair<std::string, bool>> variants;  // name, visible
};

class Renderer {
public:
    virtual ~Renderer() = default;
    // Called from one render thread at a time; `color` and `depth` are view.width × view.height.
    // Background pixels must get `background` and the far depth of view.depth_convention exactly.
    virtual void render(const protocol::ViewSpec& view, std::int32_t timestep, const std::vector<protocol::Light>& lights,
                        const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) = 0;
    // Applied between frames, never during one. False: no such variant.
    virtual bool set_variant_visible(const std::string& name, bool visible) = 0;
    virtual SceneInfo scene_info() const = 0;
    // Time the last render() spent compositing (sort-last over ranks), for FRAME_END.
    virtual double last_composite_ms() const { return 0.0; }
};

}  // namespace hrr::remote
