#pragma once
// One journal line per interval for an event that can come in storms (a
// listener's failed connections), saying how many there were meanwhile, so
// that a port scan cannot flood the journal and none goes uncounted.

#include <chrono>
#include <cstdint>
#include <optional>

namespace hrr {

class LogThrottle {
public:
    using Clock = std::chrono::steady_clock;
    explicit LogThrottle(Clock::duration interval = std::chrono::seconds(1)) : interval_(interval) {}

    // When this event is to be logged: how many were not since the last line. Nullopt: it is not.
    std::optional<std::uint64_t> admit(Clock::time_point now) {
        if (any_logged_ && now - logged_ < interval_) {
            ++held_back_;
            return std::nullopt;
        }
        any_logged_ = true;
        logged_ = now;
        const std::uint64_t held_back = held_back_;
        held_back_ = 0;
        return held_back;
    }

private:
    Clock::duration interval_;
    bool any_logged_ = false;  // not an optional time point: GCC's -O1 takes it for uninitialised
    Clock::time_point logged_{};
    std::uint64_t held_back_ = 0;
};

}  // namespace hrr
