// libFuzzer target: arbitrary datagrams into the gateway's tracking (CONFIG.md §4), as they come off
// the UDP port: ART DTrack ASCII or JSON, chosen by the first byte, through PoseTracker (the parser,
// the pose checks and tracker_to_room). Whatever it takes, the head pose it gives must stay a finite
// rigid transform: a datagram may be refused, never turn the room's views into NaN.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gateway/tracking/pose_tracker.hpp"

using namespace hrr;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    config::TrackingConfig tracking;
    tracking.source = data[0] & 1 ? config::TrackingSource::dtrack : config::TrackingSource::json;
    tracking.head_body = data[0] >> 1 & 3;
    const auto start = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
    gateway::tracking::PoseTracker tracker(tracking, start);
    const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);
    // Several datagrams in one input, split at NUL bytes, a millisecond apart.
    std::size_t from = 0;
    for (int i = 0; from <= input.size(); ++i) {
        const std::size_t end = std::min(input.find('\0', from), input.size());
        const auto now = start + std::chrono::milliseconds(i);
        tracker.on_datagram(input.substr(from, end - from), now);
        const auto pose = tracker.head(now).head_to_room;
        for (double v : pose)
            if (!std::isfinite(v)) std::abort();
        // The rotation part stays orthonormal (columns of unit length), within float-ish tolerance.
        for (int c = 0; c < 3; ++c) {
            const double n = pose[4 * c] * pose[4 * c] + pose[4 * c + 1] * pose[4 * c + 1] + pose[4 * c + 2] * pose[4 * c + 2];
            if (std::abs(n - 1) > 1e-3) std::abort();
        }
        from = end + 1;
    }
    return 0;
}
