#pragma once
// The display nodes' swap barrier (DESIGN.md), which also agrees on the frame:
// every node arrives once a tick with its complete frames (a FrameWindow) and
// leaves with the windows of all nodes combined, so the barrier that keeps the
// swaps in lockstep also says which frame is complete everywhere. A node that
// is later than `timeout` is not waited for: the others leave without an
// answer (a late swap, counted) and keep their frame; their next arrival first
// lets that barrier finish, so the k-th arrival of every node always meets the
// k-th of the others. Behind this interface: MPI on the display nodes'
// communicator in the agent, and threads in one process for tests.

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>

#include "displaynode/frame_agreement.hpp"

namespace hrr::displaynode {

class SwapBarrier {
public:
    virtual ~SwapBarrier() = default;
    // Every node's windows combined; nullopt when some node was later than `timeout`.
    virtual std::optional<FrameWindow> arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) = 0;
};

// For unit tests: `participants` threads of one process, each with its own Member.
class InProcessSwapBarrier {
public:
    explicit InProcessSwapBarrier(int participants) : participants_(participants) {}

    class Member final : public SwapBarrier {
    public:
        explicit Member(InProcessSwapBarrier& barrier) : barrier_(barrier) {}
        std::optional<FrameWindow> arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) override;

    private:
        InProcessSwapBarrier& barrier_;
        std::uint64_t arrivals_ = 0;  // this member's arrivals: the round it is in
    };

private:
    struct Round {
        int arrived = 0;
        int left = 0;  // the last to leave ends it
        FrameWindow combined;
    };

    int participants_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::map<std::uint64_t, Round> rounds_;
};

}  // namespace hrr::displaynode
