#pragma once
// Where the gateway's frames go: the MPI fan-out in the daemon, a recorder in
// tests. The link side calls these in frame order; a tile's `nodes` are the
// router's answer. A tile is handed over shared, so its pixels are never
// copied on their way to the nodes.

#include <cstdint>
#include <memory>
#include <span>

#include "protocol/cluster_messages.hpp"

namespace hrr::gateway {

class FrameSink {
public:
    virtual ~FrameSink() = default;
    // `screen_views`: the frame's request was planned with the `screens` layout (view i is screen i's own).
    virtual void frame_begins(std::uint64_t number, const protocol::FrameBegin& begin, bool screen_views) = 0;
    virtual void tile(std::uint64_t number, std::shared_ptr<const protocol::Tile> tile, std::span<const int> nodes) = 0;
    virtual void frame_ends(std::uint64_t number) = 0;
    virtual void frame_cut_off(std::uint64_t number) = 0;
    virtual void pose_tick(const protocol::cluster::PoseTick& tick) = 0;

    // Whether a frame begun now would reach the nodes (the fan-out sends one to none while a node's queue is
    // full), and how many frames went to none so far: the gateway asks the remote for no frame that would go
    // nowhere, and asks again once a frame went nowhere (else a still head would keep what it replaced).
    struct Intake {
        bool can_take_frame = true;
        std::uint64_t frames_refused = 0;
    };
    virtual Intake intake() const { return {}; }
};

}  // namespace hrr::gateway
