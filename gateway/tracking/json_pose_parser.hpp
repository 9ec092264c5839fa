#pragma once
// JSON tracking datagrams (CONFIG.md §4): {"head": [16 numbers, column-major,
// metres], "hand"?: [16]}. Bytes in, checked tracker-space poses out.

#include <optional>
#include <string>
#include <string_view>

#include "common/math/mat4.hpp"

namespace hrr::gateway::tracking {

struct JsonPoses {
    math::Mat4 head;
    std::optional<math::Mat4> hand;
};

// nullopt with `why` when it does not parse or a pose fails the checks of pose_check.hpp.
std::optional<JsonPoses> parse_json_poses(std::string_view datagram, std::string* why = nullptr);

}  // namespace hrr::gateway::tracking
