#include "gateway/status/wrong_token_limiter.hpp"

#include <algorithm>

namespace hrr::gateway {

void WrongTokenLimiter::forget_before(std::deque<Clock::time_point>& times, Clock::time_point now) const {
    while (!times.empty() && now - times.front() >= window) times.pop_front();
}

bool WrongTokenLimiter::locked_out(const std::string& address, Clock::time_point now) {
    const auto found = attempts_.find(address);
    if (found == attempts_.end()) return false;
    forget_before(found->second, now);
    if (found->second.empty()) {
        attempts_.erase(found);
        return false;
    }
    return found->second.size() >= allowed_per_window;
}

bool WrongTokenLimiter::note_wrong(const std::string& address, Clock::time_point now) {
    if (!attempts_.count(address) && attempts_.size() >= max_addresses) make_room(now);
    auto& times = attempts_[address];
    forget_before(times, now);
    const bool was_locked_out = times.size() >= allowed_per_window;
    times.push_back(now);
    // Only whether the window holds allowed_per_window is ever asked: older ones add nothing.
    while (times.size() > allowed_per_window) times.pop_front();
    return !was_locked_out && times.size() >= allowed_per_window;
}

void WrongTokenLimiter::make_room(Clock::time_point now) {
    for (auto it = attempts_.begin(); it != attempts_.end();) {
        forget_before(it->second, now);
        it = it->second.empty() ? attempts_.erase(it) : std::next(it);
    }
    if (attempts_.size() < max_addresses) return;
    const auto quietest = std::min_element(attempts_.begin(), attempts_.end(),
                                           [](const auto& a, const auto& b) { return a.second.back() < b.second.back(); });
    attempts_.erase(quietest);
}

}  // namespace hrr::gateway
