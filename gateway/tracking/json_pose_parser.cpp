#include "gateway/tracking/json_pose_parser.hpp"

#include <nlohmann/json.hpp>

#include "common/config/json_reader.hpp"
#include "gateway/tracking/pose_check.hpp"

namespace hrr::gateway::tracking {

namespace {
std::optional<math::Mat4> pose_of(const nlohmann::json& v, const char* name, std::string* why) {
    std::array<double, 16> m{};
    if (!config::numbers(v, 16, m.data())) {
        if (why) *why = std::string(name) + ": expected 16 finite numbers";
        return std::nullopt;
    }
    std::string reason;
    auto pose = checked_pose(std::span<const double, 16>(m), &reason);
    if (!pose && why) *why = std::string(name) + ": " + reason;
    return pose;
}
}  // namespace

std::optional<JsonPoses> parse_json_poses(std::string_view datagram, std::string* why) {
    const auto doc = nlohmann::json::parse(datagram.begin(), datagram.end(), nullptr, false);
    if (doc.is_discarded() || !doc.is_object()) {
        if (why) *why = "not a JSON object";
        return std::nullopt;
    }
    const auto head = doc.find("head");
    if (head == doc.end()) {
        if (why) *why = "no \"head\"";
        return std::nullopt;
    }
    JsonPoses poses;
    const auto h = pose_of(*head, "head", why);
    if (!h) return std::nullopt;
    poses.head = *h;
    if (const auto hand = doc.find("hand"); hand != doc.end() && !hand->is_null()) {
        poses.hand = pose_of(*hand, "hand", why);
        if (!poses.hand) return std::nullopt;
    }
    return poses;
}

}  // namespace hrr::gateway::tracking
