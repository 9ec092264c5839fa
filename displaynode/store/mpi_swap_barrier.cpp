#include "displaynode/store/mpi_swap_barrier.hpp"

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

// One message tag for every round: MPI never lets two messages between the same pair overtake each
// other, so the k-th receive posted for a node takes its k-th round.
constexpr int round_tag = 7;

std::uint64_t realtime_ns() {
    return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

}  // namespace

MpiSwapBarrier::MpiSwapBarrier(MPI_Comm display_nodes) {
    // A communicator of its own: a barrier's messages never meet another's, not even those of a barrier
    // before it whose rounds were left open (their receives still posted).
    MPI_Comm_dup(display_nodes, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    // Every pair of nodes exchanges a word once, here: transports that connect on first use (TCP between
    // hosts) are connected before the first round, so a round's part leaves when it is posted (a node
    // stopped during its first round to a peer would otherwise still hold that peer back).
    std::vector<int> mine(static_cast<std::size_t>(size_), rank_);
    std::vector<int> theirs(mine.size());
    MPI_Alltoall(mine.data(), 1, MPI_INT, theirs.data(), 1, MPI_INT, comm_);
}

MpiSwapBarrier::~MpiSwapBarrier() {
    if (!rounds_.empty()) {
        // Rounds that never finished (finish() was not called, or a node is gone): MPI may still write
        // their buffers, so they are not freed, and their communicator stays. A receive could be
        // cancelled, a send not.
        static auto* const kept_for_mpi = new std::vector<std::deque<Round>>;
        kept_for_mpi->push_back(std::move(rounds_));
        return;
    }
    MPI_Comm_free(&comm_);
}

bool MpiSwapBarrier::test_in_order() {
    // Older rounds finish first (every node reached them before the newer ones).
    for (Round& r : rounds_) {
        if (r.done) continue;
        int done = 0;
        MPI_Testall(int(r.requests.size()), r.requests.data(), &done, MPI_STATUSES_IGNORE);
        r.done = done != 0;
        if (!r.done) return false;
    }
    return true;
}

std::array<std::uint64_t, MpiSwapBarrier::words> MpiSwapBarrier::combined(const Round& round) const {
    std::array<std::uint64_t, words> all;
    std::copy(std::begin(round.mine), std::end(round.mine), all.begin());
    for (std::size_t at = 0; at < round.theirs.size(); at += words) {
        const std::uint64_t* b = round.theirs.data() + at;
        const FrameWindow c = combine({all[0], all[1]}, {b[0], b[1]});
        all = {c.top, c.mask, std::min(all[2], b[2]), std::max(all[3], b[3]), all[4] | b[4]};
    }
    return all;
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
    const auto others = std::size_t(size_ - 1);
    round.theirs.resize(others * words);
    round.requests.resize(2 * others, MPI_REQUEST_NULL);
    // Receives first, so that a part that comes at once finds its place waiting.
    for (int node = 0, other = 0; node < size_; ++node) {
        if (node == rank_) continue;
        MPI_Irecv(round.theirs.data() + std::size_t(other) * words, words, MPI_UINT64_T, node, round_tag, comm_, &round.requests[std::size_t(other)]);
        ++other;
    }
    for (int node = 0, other = 0; node < size_; ++node) {
        if (node == rank_) continue;
        MPI_Isend(round.mine, words, MPI_UINT64_T, node, round_tag, comm_, &round.requests[others + std::size_t(other)]);
        ++other;
    }
    const auto deadline = posting + (someone_behind ? wait_while_behind(timeout) : timeout);
    mpi::IdleBackoff backoff(16, std::chrono::microseconds(0));  // five words a node: no pieces to keep moving
    const auto answer = [&] {
        const auto all = combined(round);
        const SwapRound result = swap_round({all[0], all[1]}, all[2], all[3], now, timeout, all[4] != 0);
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
            // starved of a core, after it had arrived in time. Its part reached the others when it posted it,
            // so they may have had their answer meanwhile and switched on it; theirs are here, some tests away
            // (MPI moves messages on only inside its calls), and this node takes the answer too rather than
            // keep another frame than theirs.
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
