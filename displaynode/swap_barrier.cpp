#include "displaynode/swap_barrier.hpp"

namespace hrr::displaynode {

std::optional<FrameWindow> InProcessSwapBarrier::Member::arrive(const FrameWindow& mine, std::chrono::milliseconds timeout) {
    auto& b = barrier_;
    const std::uint64_t number = arrivals_++;
    std::unique_lock lock(b.mutex_);
    Round& r = b.rounds_[number];
    r.combined = r.arrived == 0 ? mine : combine(r.combined, mine);
    ++r.arrived;
    b.changed_.notify_all();
    const bool all = b.changed_.wait_for(lock, timeout, [&] { return r.arrived >= b.participants_; });
    const std::optional<FrameWindow> result = all ? std::optional(r.combined) : std::nullopt;
    if (++r.left == b.participants_) b.rounds_.erase(number);
    return result;
}

}  // namespace hrr::displaynode
