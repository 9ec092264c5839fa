#pragma once
// A rate from a growing total (bytes, frames) sampled over time: the average
// over the last second or ten, as the status page shows them. The caller
// passes the time; samples older than the longest window are let go.

#include <chrono>
#include <cstdint>
#include <deque>
#include <utility>

namespace hrr::gateway {

class RateMeter {
public:
    using Clock = std::chrono::steady_clock;
    explicit RateMeter(std::chrono::seconds longest = std::chrono::seconds(10)) : longest_(longest) {}

    void sample(Clock::time_point now, std::uint64_t total) {
        samples_.emplace_back(now, total);
        while (samples_.size() > 2 && now - samples_[1].first >= longest_) samples_.pop_front();
    }
    // Per second over the last `window` (shorter when fewer samples exist); 0 before two samples.
    double per_second(std::chrono::duration<double> window) const {
        if (samples_.size() < 2) return 0;
        const auto& [now, total] = samples_.back();
        auto from = samples_.begin();
        // The newest sample at least `window` old, or the oldest there is.
        while (std::next(from) != samples_.end() && now - std::next(from)->first >= window) ++from;
        const double seconds = std::chrono::duration<double>(now - from->first).count();
        return seconds > 0 ? double(total - from->second) / seconds : 0;
    }

private:
    std::chrono::seconds longest_;
    std::deque<std::pair<Clock::time_point, std::uint64_t>> samples_;
};

}  // namespace hrr::gateway
