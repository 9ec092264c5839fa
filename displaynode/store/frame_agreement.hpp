#pragma once
// Which remote frame every display node shows (DESIGN.md): a frame becomes
// current only when it is complete on every node, so all screens show the same
// frame and timestep. Each tick every node offers its complete frames as a
// window: the newest number it has (`top`) and a bitmask of the 64 numbers
// down from it. Windows combine by aligning to the larger top and ANDing (a
// number above a node's top is not complete there); the newest set bit of the
// result is the newest frame complete everywhere. A node that lost a frame
// holds the others back to the newest frame it does have, and no longer: once
// it completes a newer one, that one is agreed on.
//
// The arithmetic is here; the exchange is the swap barrier's (swap_barrier.hpp),
// which carries the windows once a tick.

#include <cstdint>
#include <optional>
#include <span>

namespace hrr::displaynode {

struct FrameWindow {
    std::uint64_t top = 0;   // the newest complete frame; 0: none
    std::uint64_t mask = 0;  // bit i: frame top − i is complete
    bool operator==(const FrameWindow&) const = default;
};

FrameWindow window_of(std::span<const std::uint64_t> complete);
// Commutative and associative: the windows of two sets of nodes, as one.
FrameWindow combine(const FrameWindow& a, const FrameWindow& b);
// The newest frame complete in every node the window stands for.
std::optional<std::uint64_t> newest_common(const FrameWindow& all);

}  // namespace hrr::displaynode
