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
bool fail(std::string* why, const char* text) {
    if (why) *why = text;
    return false;
}

bool read_wand(const nlohmann::json& v, JsonWand& wand, std::string* why) {
    if (!v.is_object()) return fail(why, "wand: expected {\"pose\", \"buttons\", \"axes\"}");
    if (const auto pose = v.find("pose"); pose != v.end() && !pose->is_null()) {
        wand.pose = pose_of(*pose, "wand pose", why);
        if (!wand.pose) return false;
    }
    if (const auto buttons = v.find("buttons"); buttons != v.end()) {
        if (!buttons->is_number_unsigned() || buttons->get<std::uint64_t>() > 0xffffffffu)
            return fail(why, "wand buttons: expected a bit mask (an integer 0..2^32-1)");
        wand.buttons = buttons->get<std::uint32_t>();
    }
    if (const auto axes = v.find("axes"); axes != v.end()) {
        if (!config::numbers(*axes, 2, wand.axes.data())) return fail(why, "wand axes: expected [x, y]");
        for (double a : wand.axes)
            if (a < -1.0 || a > 1.0) return fail(why, "wand axes: each in [-1, 1]");
    }
    return true;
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
    if (const auto wand = doc.find("wand"); wand != doc.end() && !wand->is_null()) {
        JsonWand w;
        if (!read_wand(*wand, w, why)) return std::nullopt;
        poses.wand = w;
    }
    return poses;
}

}  // namespace hrr::gateway::tracking
