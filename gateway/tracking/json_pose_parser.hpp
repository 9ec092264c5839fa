#pragma once
// JSON tracking datagrams (CONFIG.md §4, §4a): {"head": [16 numbers, column-major,
// metres], "hand"?: [16], "wand"?: {"pose": [16] or null, "buttons": mask, "axes": [x, y]}}.
// Bytes in, checked tracker-space poses out.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/math/mat4.hpp"

namespace hrr::gateway::tracking {

struct JsonWand {
    std::optional<math::Mat4> pose;  // null: untracked (its buttons and axes still count)
    std::uint32_t buttons = 0;
    std::array<double, 2> axes{0, 0};
};

struct JsonPoses {
    math::Mat4 head;
    std::optional<math::Mat4> hand;
    std::optional<JsonWand> wand;
};

// nullopt with `why` when it does not parse or a pose fails the checks of pose_check.hpp.
std::optional<JsonPoses> parse_json_poses(std::string_view datagram, std::string* why = nullptr);

}  // namespace hrr::gateway::tracking
