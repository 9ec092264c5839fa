#include "displaynode/mpi_swap_barrier.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>
#include <thread>

#include "common/mpi/cluster_comms.hpp"

namespace hrr::displaynode {

namespace {

using Clock = std::chrono::steady_clock;

void combine_rounds(void* in, void* inout, int* count, MPI_Datatype*) {
    const auto* a = static_cast<const std::uint64_t*>(in);
    auto* b = static_cast<std::uint64_t*>(inout);
    for (int i = 0; i < *count; ++i, a += 5, b += 5) {
        const FrameWindow c = combine({a[0], a[1]}, {b[0], b[1]});
        b[0] = c.top;
        b[1] = c.mask;
        b[2] = std::min(a[2], b[2]);
        b[3] = std::max(a[3], b[3]);
        b[4] = a[4] | b[4];
    }
}

std::uint64_t realtime_ns() {
    return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

}  // namespace

MpiSwapBarrier::MpiSwapBarrier(MPI_Comm display_nodes) : comm_(display_nodes) {
    MPI_Type_contiguous(5, MPI_UINT64_T, &window_type_);
    MPI_Type_commit(&window_type_);
    MPI_Op_create(&combine_rounds, /*commute=*/1, &combine_op_);
}

MpiSwapBarrier::~MpiSwapBarrier() {
    if (!rounds_.empty()) {
        // Rounds that never finished (finish() was not called, or a node is gone): MPI may still write
        // their buffers and use the op, so neither is freed. A collective cannot be cancelled.
        static auto* const kept_for_mpi = new std::vector<std::deque<Round>>;
        kept_for_mpi->push_back(std::move(rounds_));
        return;
    }
    MPI_Op_free(&combine_op_);
    MPI_Type_free(&window_type_);
}

bool MpiSwapBarrier::test_in_order() {
    // Older rounds finish first (every node reached them before the newer ones).
    for (Round& r : rounds_) {
        if (r.done) continue;
        int done = 0;
        MPI_Test(&r.request, &done, MPI_STATUS_IGNORE);
        r.done = done != 0;
        if (!r.done) return false;
    }
    return true;
}

std::optional<SwapRound> MpiSwapBarrier::arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) {
    if (rounds_.size() >= max_rounds_behind)
        throw std::runtime_error("the swap barrier has waited " + std::to_string(max_rounds_behind) + " rounds for a display node: it is gone");
    // A node already later than a whole timeout (an older round open for that long) is not waited for
    // again at every tick: the others go on at their rate, switching no frame, until it is back. A
    // round open for less (a node a tick behind) is waited for as ever.
    const auto posting = Clock::now();
    const bool someone_behind = !test_in_order() && std::any_of(rounds_.begin(), rounds_.end(), [&](const Round& r) {
        return !r.done && posting - r.posted >= timeout;
    });
    Round& round = rounds_.emplace_back();
    round.posted = posting;
    const std::uint64_t now = realtime_ns();
    round.mine[0] = mine.top;
    round.mine[1] = mine.mask;
    round.mine[2] = round.mine[3] = now;
    round.mine[4] = someone_behind ? 1 : 0;
    MPI_Iallreduce(round.mine, round.all, 1, window_type_, combine_op_, comm_, &round.request);
    const auto deadline = posting + (someone_behind ? wait_while_behind(timeout) : timeout);
    mpi::IdleBackoff backoff(16, std::chrono::microseconds(0));  // five words: no pieces to keep moving
    const auto answer = [&] {
        const SwapRound result = swap_round({round.all[0], round.all[1]}, round.all[2], round.all[3], now, timeout, round.all[4] != 0);
        rounds_.clear();  // this one and every older one are done
        return result;
    };
    while (true) {
        if (test_in_order()) return answer();
        while (!rounds_.empty() && rounds_.front().done) rounds_.pop_front();
        const auto pause = backoff.next_wait();
        if (pause.count() == 0) continue;
        if (const auto at = Clock::now(); at >= deadline) {
            // Woken well past the deadline (its sleep ends on it): this process was not running, stopped or
            // starved of a core, after it had arrived in time. The others may have had their answer meanwhile
            // and switched on it; it is here, some tests away (MPI moves a collective on only inside its
            // calls), and this node takes it too rather than keep another frame than theirs.
            // (Not where a node was behind when this round began: it cannot have ended, and the nodes waiting
            // on a stalled one must keep their rate.)
            if (!someone_behind && at - deadline >= std::chrono::milliseconds(1))
                for (int test = 0; test < 64; ++test)
                    if (test_in_order()) {
                        spdlog::info("swap round answered {:.0f} ms past its deadline: this process was held up (stopped, or starved of a core)",
                                     std::chrono::duration<double, std::milli>(at - deadline).count());
                        return answer();
                    }
            return std::nullopt;  // late: `round` stays outstanding
        }
        std::this_thread::sleep_for(std::min(pause, std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now())));
    }
}

bool MpiSwapBarrier::finish(std::chrono::milliseconds limit) {
    const auto deadline = Clock::now() + limit;
    mpi::IdleBackoff backoff(16, std::chrono::microseconds(0));  // five words: no pieces to keep moving
    while (!test_in_order()) {
        if (Clock::now() >= deadline) return false;
        backoff.idle();
    }
    rounds_.clear();
    return true;
}

}  // namespace hrr::displaynode
