// libFuzzer target: arbitrary datagrams into the gateway's tracking (CONFIG.md §4), as they come off
// the UDP port: ART DTrack ASCII or JSON, chosen by the first byte, through PoseTracker (the parser,
// the pose checks and tracker_to_room). Whatever it takes, the head pose it gives must stay a finite
// rigid transform (RᵀR = I, det R = +1, within a tolerance looser than the pose checks' own), under a
// tracker_to_room the first byte turns: a datagram may be refused, never turn the room's views into NaN.
// The wand it gives (6df2 flysticks, JSON "wand") flies a Navigation at every datagram: its axes stay in
// [-1, 1] and N stays finite and rigid, whatever the buttons and joystick say.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gateway/tracking/pose_tracker.hpp"

using namespace hrr;

namespace {
// Finite, RᵀR = I and det R = +1: column-major, column k at m[4k..4k+2].
void check_rigid(const math::Mat4& pose) {
    for (double v : pose)
        if (!std::isfinite(v)) std::abort();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            const double dot = pose[4 * a] * pose[4 * b] + pose[4 * a + 1] * pose[4 * b + 1] + pose[4 * a + 2] * pose[4 * b + 2];
            if (std::abs(dot - (a == b ? 1.0 : 0.0)) > 1e-2) std::abort();
        }
    if (std::abs(math::determinant(pose) - 1) > 1e-2) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    config::TrackingConfig tracking;
    tracking.source = data[0] & 1 ? config::TrackingSource::dtrack : config::TrackingSource::json;
    tracking.head_body = data[0] >> 1 & 3;
    // A rigid tracker_to_room: a turn about +y by a multiple of 22.5°, and an offset.
    const double turn = (data[0] >> 3) * 22.5 * std::acos(-1.0) / 180, c = std::cos(turn), s = std::sin(turn);
    tracking.tracker_to_room = {c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0.5, -1.0, 2.0, 1};
    const auto start = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
    config::InteractionConfig interaction;
    interaction.wand_body = data[0] >> 1 & 1;
    interaction.navigation = data[0] & 0x80 ? config::NavigationMode::walk : config::NavigationMode::fly;
    gateway::tracking::PoseTracker tracker(tracking, interaction, start);
    // What the wand says flies the scene: whatever the datagrams hold, N stays finite and rigid.
    views::Navigation navigation(interaction);
    const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);
    // Several datagrams in one input, split at NUL bytes, a millisecond apart.
    std::size_t from = 0;
    for (int i = 0; from <= input.size(); ++i) {
        const std::size_t end = std::min(input.find('\0', from), input.size());
        const auto now = start + std::chrono::milliseconds(i);
        tracker.on_datagram(input.substr(from, end - from), "127.0.0.1", now);
        const views::WandState wand = tracker.wand(now);
        for (double a : wand.axes)
            if (!(a >= -1.0 && a <= 1.0)) std::abort();
        if (!math::all_finite(wand.pointer_to_room)) std::abort();
        navigation.step(1.0 / 60, {0, 1.7, 0}, wand);
        check_rigid(navigation.transform());
        const auto pose = tracker.head(now).head_to_room;
        check_rigid(pose);
        from = end + 1;
    }
    return 0;
}
