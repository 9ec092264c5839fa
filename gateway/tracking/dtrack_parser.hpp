#pragma once
// ART DTrack2/DTrack3 ASCII output (CONFIG.md §4, §4a): one frame per datagram,
// of which the `6d` line (`6d N [id q][x y z η θ φ][r0 … r8]…`) and the `6df2`
// line of the flysticks (`6df2 D N [id q nbt nct][x y z][r0 … r8][b …][c …]…`)
// matter — ids from 0, positions in millimetres, rotations column by column.
// Other lines are ignored. Bytes in, bodies out; no sockets.

#include <array>
#include <cstdint>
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

// A flystick: a body with buttons (⌈nbt/32⌉ words, button k = bit k mod 32 of word k / 32) and
// controllers (c0 joystick x, right positive; c1 joystick y, forward positive; each in [−1, 1]).
struct DtrackFlystick {
    DtrackBody body;
    int button_count = 0;              // nbt, at most 128
    std::vector<std::uint32_t> buttons;
    std::vector<double> controllers;   // nct of them, at most 16
    bool pressed(int button) const {
        return button >= 0 && button < button_count && ((buttons[std::size_t(button / 32)] >> (button % 32)) & 1u);
    }
};

struct DtrackFrame {
    std::optional<long long> frame_counter;  // the `fr` line, when present
    std::vector<DtrackBody> bodies;          // the `6d` line's; empty when the datagram has none
    std::vector<DtrackFlystick> flysticks;   // the `6df2` line's
};

// nullopt, with the reason in `why`, when the datagram does not parse.
std::optional<DtrackFrame> parse_dtrack(std::string_view datagram, std::string* why = nullptr);

}  // namespace hrr::gateway::tracking
