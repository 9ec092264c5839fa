#pragma once
// ART DTrack2/DTrack3 ASCII output (CONFIG.md §4): one frame per datagram, of
// which only the `6d` line matters: `6d N [id q][x y z η θ φ][r0 … r8]…` —
// body ids from 0, position in millimetres, the rotation matrix column by
// column. Other lines are ignored. Bytes in, bodies out; no sockets.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hrr::gateway::tracking {

struct DtrackBody {
    int id = 0;
    double quality = 0;                   // < 0: not tracked in this frame
    std::array<double, 3> position_mm{};
    std::array<double, 9> rotation{};     // column-major: r0 r1 r2 is the first column
};

struct DtrackFrame {
    std::optional<long long> frame_counter;  // the `fr` line, when present
    std::vector<DtrackBody> bodies;          // the `6d` line's; empty when the datagram has none
};

// nullopt, with the reason in `why`, when the datagram does not parse.
std::optional<DtrackFrame> parse_dtrack(std::string_view datagram, std::string* why = nullptr);

}  // namespace hrr::gateway::tracking
