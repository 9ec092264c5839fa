#pragma once
// Fan-out over MPI (DESIGN.md: Fanout): per-node bounded queues of whole
// frames (NodeQueue) → non-blocking sends, a few in flight per node, so a
// slow or stuck node never stalls the link. Every node is sent the same
// frames (the nodes show only a frame every one of them has): where a node's
// queue is full, a new frame goes to none (`frames_dropped` for the full
// ones, `frames_withheld` for the rest), so a slow node sets the pace of the
// frames, never stops them; the frame after such frames keeps the pixels of
// the last one sent, and gets as content only the tiles they changed. Ticks
// and marks go in synchronous mode (done when the node has taken them), so
// that what waits for a slow node waits here, in bounds, not in MPI. Each
// node gets, per frame: the frame's views, the tiles routed to it, and last a
// frame-completion mark with the number of tiles it got; nodes that need no
// tile still get views and mark. Pose ticks travel on the control
// communicator and are never queued behind frames: a node gets the newest
// tick not yet sent to it. An UNCHANGED tile goes as that flag only to the
// nodes that hold the tile from their frame before (TileContinuity).
//
// Threads: any thread may feed it; run() is the process's one MPI thread
// (MPI_THREAD_FUNNELED) and returns after stop() once every node was told.

#include <condition_variable>
#include <optional>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "common/mpi/cluster_comms.hpp"
#include "gateway/frame_sink.hpp"
#include "gateway/motion_to_photon.hpp"
#include "gateway/node_counters.hpp"
#include "gateway/node_queue.hpp"
#include "gateway/tile_continuity.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::gateway {

class MpiFanout final : public FrameSink {
public:
    MpiFanout(const mpi::ClusterComms& comms, std::size_t queue_frames, std::size_t max_in_flight_per_node = 8);

    void frame_begins(std::uint64_t number, const protocol::FrameBegin& begin, bool screen_views) override;
    // `nodes`: the ranks that need the tile (Router::nodes_for).
    void tile(std::uint64_t number, std::shared_ptr<const protocol::Tile> tile, std::span<const int> nodes) override;
    void frame_ends(std::uint64_t number) override;
    void frame_cut_off(std::uint64_t number) override;
    void pose_tick(const protocol::cluster::PoseTick& tick) override;
    Intake intake() const override;

    // The MPI thread's loop. After stop(), what is queued goes out (for at most
    // `drain_limit`), then every node gets Stop, and run() returns.
    void run(std::chrono::milliseconds drain_limit = std::chrono::milliseconds(2000));
    void stop();

    std::vector<NodeCounters> counters() const;
    // The last image of `screen` that its node sent (a PNG), null before the first. Any thread.
    std::shared_ptr<const std::vector<std::uint8_t>> screen_image(const std::string& screen) const;
    // The nodes' swaps of moving ticks end its samples: the request loop's ticks begin them (GatewayCore).
    MotionToPhoton& motion_to_photon() { return motion_; }

private:
    struct InFlight {
        MPI_Request request;
        bool control;             // a tick, which frames in flight do not hold back
        Outgoing message;         // kept until MPI is done with its bytes
    };
    struct Node {
        int rank;
        NodeQueue frames;
        Outgoing tick;            // the newest tick not yet sent
        std::uint32_t tiles_in_frame = 0;
        std::vector<InFlight> in_flight;  // the MPI thread's alone
        NodeCounters counters;
        std::map<std::string, std::shared_ptr<const std::vector<std::uint8_t>>> screen_images;  // at most max_screens_per_node
        bool reports = false;  // it has sent something on the control communicator: at the end it says done
        bool done = false;     // it said so (cluster::Stop): nothing more of it is on its way
    };
    static constexpr std::size_t max_screens_per_node = 64;
    struct Send {
        Node* node;
        Outgoing message;
        MPI_Comm comm;
    };
    static std::vector<int> display_ranks(const mpi::ClusterComms& comms);
    static Outgoing message(const protocol::cluster::ClusterMessage& m, bool is_mark = false);
    static Outgoing tile_message(std::uint64_t number, std::shared_ptr<const protocol::Tile> tile);
    InFlight start_send(const Send& send) const;
    static constexpr std::size_t max_control_in_flight = 2;
    bool receive_reports();
    void take_sendable(std::vector<Send>& sends);  // into `sends`, reused: no allocation a turn
    bool all_sent() const;
    template <class Change>
    void feed(Change&& change);
    void wait_for_work(std::unique_lock<std::mutex>& lock, std::chrono::microseconds limit);
    bool a_queue_is_full() const;  // a node holds queue_frames_ frames unsent: a new frame goes to none

    const mpi::ClusterComms& comms_;
    std::size_t queue_frames_;
    std::size_t max_in_flight_;
    mutable std::mutex mutex_;
    std::condition_variable work_;
    std::vector<std::unique_ptr<Node>> nodes_;
    std::map<int, Node*> by_rank_;
    TileContinuity continuity_;  // what each node holds of its frame before, for UNCHANGED tiles
    std::optional<std::uint64_t> refused_;  // the frame coming in goes to no node (a node's queue is full)
    std::optional<std::uint64_t> last_sent_;  // the last frame that went to the nodes: what the next one keeps
    std::uint64_t frames_refused_ = 0;
    bool stopping_ = false;
    bool waiting_ = false;  // the MPI thread sleeps on work_
    MotionToPhoton motion_;
};

}  // namespace hrr::gateway
