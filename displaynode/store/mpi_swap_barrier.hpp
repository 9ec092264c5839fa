#pragma once
// The swap barrier over MPI (swap_barrier.hpp): a tick's round is every node
// sending its frame window and arrival time (CLOCK_REALTIME, which the
// cluster's clocks keep within far less than a timeout) straight to every
// other node on the display nodes' own communicator (the gateway is not in
// it), and combining what it receives; waited for without spinning a core.
// Not an allreduce: its algorithms have some nodes forward what others sent,
// so a node stopped right after it arrived (a process held up) held the
// others' answer back until it woke, and they gave up on a round it then
// found answered, and showed another frame than theirs. Sent directly, a
// node's part is with the others once it has posted it (a small message goes
// eagerly over connections made when the barrier was made), whatever becomes
// of it after. N−1 sends and receives of 40 bytes a
// node a tick: nothing for the dozens of nodes a CAVE or a wall has. A round
// that some node is late for stays outstanding and finishes when that node
// arrives; messages between two nodes never overtake each other, so the k-th
// arrivals always meet. At most max_rounds_behind may be outstanding, beyond
// which a node is taken as gone. Before MPI ends, finish() lets the
// outstanding rounds end; what cannot end is left to the process, on purpose.
// Called on the node's one MPI thread.

#include <mpi.h>

#include <array>
#include <deque>
#include <vector>

#include "displaynode/store/swap_barrier.hpp"

namespace hrr::displaynode {

class MpiSwapBarrier final : public SwapBarrier {
public:
    explicit MpiSwapBarrier(MPI_Comm display_nodes);
    ~MpiSwapBarrier() override;
    MpiSwapBarrier(const MpiSwapBarrier&) = delete;
    MpiSwapBarrier& operator=(const MpiSwapBarrier&) = delete;

    // Throws std::runtime_error when max_rounds_behind rounds are outstanding: some node stopped arriving.
    std::optional<SwapRound> arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) override;
    // Every node arrives as often as the others, so rounds still outstanding at the end finish soon.
    // False when they did not within `limit`.
    bool finish(std::chrono::milliseconds limit);

private:
    static constexpr int words = 5;  // top, mask, first arrival, last arrival, someone behind
    struct Round {
        std::uint64_t mine[words];
        std::vector<std::uint64_t> theirs;  // words from each other node, in rank order
        std::vector<MPI_Request> requests;  // a send to and a receive from each other node
        bool done = false;
        std::chrono::steady_clock::time_point posted;
    };
    // Every node's part combined: what each leaves the round with.
    std::array<std::uint64_t, words> combined(const Round& round) const;
    MPI_Comm comm_ = MPI_COMM_NULL;  // the display nodes' communicator, duplicated
    int rank_ = 0, size_ = 1;
    bool test_in_order();  // tests the outstanding rounds oldest first; true when all are done
    std::deque<Round> rounds_;  // outstanding, oldest first; a deque keeps their buffers in place
};

}  // namespace hrr::displaynode
