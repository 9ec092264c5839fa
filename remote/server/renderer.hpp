#pragma once
// What any renderer implements to act as an HRR/1 server: "render these views
// (matrices, size, depth convention) at this timestep with these lights,
// variants and parameters into RGBA + window depth". The server library does everything else.
//
// Threading contract: RenderServer calls every method from one thread, its
// render thread (scene_info() also once in its constructor, before that
// thread starts), never two at once. A Renderer therefore needs no locks; it
// may use threads of its own inside render(). What other threads need to know
// of the scene, the server keeps in a snapshot taken on the render thread.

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
    // What the server announces (PARAMETER_INFO, parameter_count and ids filled in),
    // each with its current value.
    std::vector<protocol::ParameterInfo> parameters;
};

class Renderer {
public:
    virtual ~Renderer() = default;
    // `color` and `depth` are view.width × view.height. May throw (std::exception): the
    // request is then refused with ERROR 6 and the server goes on.
    // Background pixels must get `background` and the far depth of view.depth_convention exactly.
    virtual void render(const protocol::ViewSpec& view, std::int32_t timestep, const std::vector<protocol::Light>& lights,
                        const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) = 0;
    // Applied between frames, never during one. False: no such variant.
    virtual bool set_variant_visible(const std::string& name, bool visible) = 0;
    // Applied between frames, never during one; `value` has already passed parameter_rules
    // against scene_info()'s announcement of that id. A changed value advances modification_count.
    virtual void set_parameter(std::uint16_t parameter_id, const protocol::ParameterValue& value) = 0;
    virtual SceneInfo scene_info() const = 0;
    // Time the last render() spent compositing (sort-last over ranks), for FRAME_END.
    virtual double last_composite_ms() const { return 0.0; }
};

}  // namespace hrr::remote
