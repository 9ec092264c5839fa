#pragma once
// The swap barrier over MPI (swap_barrier.hpp): one non-blocking allreduce a
// tick on the display nodes' own communicator (the gateway is not in it) of
// each node's frame window and arrival time (CLOCK_REALTIME, which the
// cluster's clocks keep within far less than a timeout), combined by a
// user-defined operation, waited for without spinning a core. A round that
// some node is late for stays outstanding and finishes when that node arrives;
// at most max_rounds_behind may be outstanding, beyond which a node is taken as gone. Before
// MPI ends, finish() lets the outstanding rounds end; what cannot end is left
// to the process, on purpose. Called on the node's one MPI thread.

#include <mpi.h>

#include <deque>

#include "displaynode/swap_barrier.hpp"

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
    struct Round {
        std::uint64_t mine[5];  // top, mask, first arrival, last arrival, someone behind
        std::uint64_t all[5];
        MPI_Request request = MPI_REQUEST_NULL;
        bool done = false;
        std::chrono::steady_clock::time_point posted;
    };
    MPI_Comm comm_;
    MPI_Datatype window_type_ = MPI_DATATYPE_NULL;
    MPI_Op combine_op_ = MPI_OP_NULL;
    bool test_in_order();  // tests the outstanding rounds oldest first; true when all are done
    std::deque<Round> rounds_;  // outstanding, oldest first; a deque keeps their buffers in place
};

}  // namespace hrr::displaynode
