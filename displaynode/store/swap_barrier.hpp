#pragma once
// The display nodes' swap barrier (DESIGN.md), which also agrees on the frame:
// every node arrives once a tick with its complete frames (a FrameWindow) and
// its arrival time, and leaves with the windows of all nodes combined and the
// first and last arrival, so the barrier that keeps the swaps in lockstep also
// says which frame is complete everywhere. A node later than `timeout` is not
// waited for: the others leave without an answer and keep their frame; the
// late one learns from the arrival times that it was late (and counts it), and
// keeps its frame too, so the screens never disagree; one woken well past its
// deadline after it arrived in time (a stopped process) takes the answer the
// others had meanwhile (its part reached them when it posted it:
// mpi_swap_barrier.hpp). While a node is missing
// from a round open for a whole timeout, they wait for it no more (only briefly,
// wait_while_behind): each arrival leaves without an answer, so they keep their
// rate (on their frame) however long it stalls, until it is back. The k-th arrival of
// every node always meets the k-th of the others. Behind this interface: MPI on the display nodes'
// communicator in the agent, and threads in one process for tests.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>

#include "displaynode/store/frame_agreement.hpp"

namespace hrr::displaynode {

// What every node learns at a round: the same for all of them.
struct SwapRound {
    FrameWindow frames;           // every node's windows combined
    bool late = false;            // the last node came more than half the timeout after the first: nobody
                                  // switches frame on this round (a node that gave up waiting has no answer)
    bool this_node_late = false;  // and the last was this node: its late swap, reported
};

class SwapBarrier {
public:
    virtual ~SwapBarrier() = default;
    // Every node's windows combined; nullopt when some node was later than `timeout`.
    virtual std::optional<SwapRound> arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) = 0;
};

// Rounds a node may fall behind the others (34 s at 60 Hz) before it is taken as gone; a node that
// missed ticks arrives for each of them, up to this many.
inline constexpr std::uint64_t max_rounds_behind = 2048;
// How long an arrival waits while a node is behind: enough for the rounds to make progress (MPI
// moves a collective on only inside its calls) when that node comes back, short of a frame's time.
inline std::chrono::milliseconds wait_while_behind(std::chrono::milliseconds timeout) {
    return std::clamp(timeout / 25, std::chrono::milliseconds(1), std::chrono::milliseconds(10));
}

// A round's result from the arrival times of its first and last node, in nanoseconds on one clock.
// `someone_behind`: some node arrived while a node was behind, so waited only briefly and may have
// left without an answer: the round is late for everybody, so that nobody switches on it alone.
SwapRound swap_round(const FrameWindow& frames, std::uint64_t first_ns, std::uint64_t last_ns, std::uint64_t mine_ns,
                     std::chrono::milliseconds timeout, bool someone_behind = false);

// For unit tests: `participants` threads of one process, each with its own Member.
class InProcessSwapBarrier {
public:
    explicit InProcessSwapBarrier(int participants) : participants_(participants) {}

    class Member final : public SwapBarrier {
    public:
        explicit Member(InProcessSwapBarrier& barrier) : barrier_(barrier) {}
        std::optional<SwapRound> arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) override;

    private:
        InProcessSwapBarrier& barrier_;
        std::uint64_t arrivals_ = 0;  // this member's arrivals: the round it is in
    };

private:
    struct Round {
        int arrived = 0;
        int left = 0;  // the last to leave ends it
        FrameWindow combined;
        std::uint64_t first_ns = UINT64_MAX, last_ns = 0;
        bool someone_behind = false;
    };

    int participants_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::map<std::uint64_t, Round> rounds_;
};

}  // namespace hrr::displaynode
