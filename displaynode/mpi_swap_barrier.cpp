#include "displaynode/mpi_swap_barrier.hpp"

#include <stdexcept>
#include <thread>

#include "common/mpi/cluster_comms.hpp"

namespace hrr::displaynode {

namespace {

constexpr std::size_t max_outstanding = 256;
using Clock = std::chrono::steady_clock;

void combine_windows(void* in, void* inout, int* count, MPI_Datatype*) {
    const auto* a = static_cast<const std::uint64_t*>(in);
    auto* b = static_cast<std::uint64_t*>(inout);
    for (int i = 0; i < *count; ++i) {
        const FrameWindow c = combine({a[2 * i], a[2 * i + 1]}, {b[2 * i], b[2 * i + 1]});
        b[2 * i] = c.top;
        b[2 * i + 1] = c.mask;
    }
}

}  // namespace

MpiSwapBarrier::MpiSwapBarrier(MPI_Comm display_nodes) : comm_(display_nodes) {
    MPI_Type_contiguous(2, MPI_UINT64_T, &window_type_);
    MPI_Type_commit(&window_type_);
    MPI_Op_create(&combine_windows, /*commute=*/1, &combine_op_);
}

MpiSwapBarrier::~MpiSwapBarrier() {
    // Rounds still outstanding are left to MPI_Finalize: cancelling a collective is not allowed. Their
    // buffers go with this object, so it lives as long as the node's MPI job does (run_node's scope).
    MPI_Op_free(&combine_op_);
    MPI_Type_free(&window_type_);
}

std::optional<FrameWindow> MpiSwapBarrier::arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) {
    if (rounds_.size() >= max_outstanding) throw std::runtime_error("the swap barrier has waited 256 rounds for a display node: it is gone");
    Round& round = rounds_.emplace_back();
    round.mine[0] = mine.top;
    round.mine[1] = mine.mask;
    MPI_Iallreduce(round.mine, round.all, 1, window_type_, combine_op_, comm_, &round.request);
    const auto deadline = Clock::now() + timeout;
    mpi::IdleBackoff backoff;
    while (true) {
        // Older rounds finish first (every node reached them before this one); finished ones go.
        for (Round& r : rounds_) {
            if (r.done) continue;
            int done = 0;
            MPI_Test(&r.request, &done, MPI_STATUS_IGNORE);
            r.done = done != 0;
            if (!r.done) break;
        }
        if (round.done) {
            const FrameWindow all{round.all[0], round.all[1]};
            rounds_.clear();  // this one and every older one are done
            return all;
        }
        while (!rounds_.empty() && rounds_.front().done) rounds_.pop_front();
        const auto pause = backoff.next_wait();
        if (pause.count() == 0) continue;
        if (Clock::now() >= deadline) return std::nullopt;  // late: `round` stays outstanding
        std::this_thread::sleep_for(std::min(pause, std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now())));
    }
}

}  // namespace hrr::displaynode
