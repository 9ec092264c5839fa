#include "displaynode/store/swap_barrier.hpp"

namespace hrr::displaynode {

SwapRound swap_round(const FrameWindow& frames, std::uint64_t first_ns, std::uint64_t last_ns, std::uint64_t mine_ns,
                     std::chrono::milliseconds timeout, bool someone_behind) {
    // Half the timeout: a round that some node gave up on (after a whole timeout) is late for every node.
    const auto half = std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count()) / 2;
    SwapRound r{frames, someone_behind || last_ns - first_ns > half, false};
    r.this_node_late = last_ns - first_ns > half && mine_ns == last_ns;
    return r;
}

std::optional<SwapRound> InProcessSwapBarrier::Member::arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) {
    auto& b = barrier_;
    const std::uint64_t number = arrivals_++;
    const auto now = std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
    std::unique_lock lock(b.mutex_);
    Round& r = b.rounds_[number];
    // As the MPI barrier: a node still missing from an older round is not waited for again.
    const auto timeout_ns = std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count());
    const bool someone_behind = std::any_of(b.rounds_.begin(), b.rounds_.find(number), [&](const auto& older) {
        return older.second.arrived < b.participants_ && now - older.second.first_ns >= timeout_ns;
    });
    r.combined = r.arrived == 0 ? mine : combine(r.combined, mine);
    r.first_ns = std::min(r.first_ns, now);
    r.last_ns = std::max(r.last_ns, now);
    r.someone_behind = r.someone_behind || someone_behind;
    ++r.arrived;
    b.changed_.notify_all();
    const bool all = b.changed_.wait_for(lock, someone_behind ? wait_while_behind(timeout) : timeout, [&] { return r.arrived >= b.participants_; });
    const std::optional<SwapRound> result = all ? std::optional(swap_round(r.combined, r.first_ns, r.last_ns, now, timeout, r.someone_behind)) : std::nullopt;
    if (++r.left == b.participants_) b.rounds_.erase(number);
    return result;
}

}  // namespace hrr::displaynode
