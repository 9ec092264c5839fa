#pragma once
// The swap barrier over MPI (swap_barrier.hpp): one non-blocking allreduce of
// the nodes' frame windows a tick on the display nodes' own communicator (the
// gateway is not in it), combined by a user-defined operation, waited for
// without spinning a core. A round that some node is late for stays
// outstanding and finishes when that node arrives; at most 256 may be
// outstanding (over 4 s at 60 Hz), beyond which a node is taken as gone.
// Called on the node's one MPI thread.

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

    // Throws std::runtime_error when 256 rounds are outstanding: some node stopped arriving.
    std::optional<FrameWindow> arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) override;

private:
    struct Round {
        std::uint64_t mine[2];
        std::uint64_t all[2];
        MPI_Request request = MPI_REQUEST_NULL;
        bool done = false;
    };
    MPI_Comm comm_;
    MPI_Datatype window_type_ = MPI_DATATYPE_NULL;
    MPI_Op combine_op_ = MPI_OP_NULL;
    std::deque<Round> rounds_;  // outstanding, oldest first; a deque keeps their buffers in place
};

}  // namespace hrr::displaynode
