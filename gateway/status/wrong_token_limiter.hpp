#pragma once
// CONFIG.md §5: an address that presented 10 wrong tokens in the last minute
// gets 429 from the 11th request on, until the minute has passed or it
// presents the right token. Guessing a 16-character token at 10 a minute is
// hopeless; a user who mistyped it is back within the minute. The time comes
// from the caller, so the minute is tested without waiting for one, and the
// addresses it remembers are bounded (a flood from many addresses evicts the
// quietest, never grows the gateway).

#include <chrono>
#include <cstddef>
#include <deque>
#include <string>
#include <unordered_map>

namespace hrr::gateway {

class WrongTokenLimiter {
public:
    using Clock = std::chrono::steady_clock;
    static constexpr std::size_t allowed_per_window = 10;
    static constexpr std::chrono::seconds window{60};
    static constexpr std::size_t max_addresses = 4096;

    // 10 or more wrong tokens from `address` within the window before `now`.
    bool locked_out(const std::string& address, Clock::time_point now);
    void note_wrong(const std::string& address, Clock::time_point now);
    std::size_t addresses() const { return attempts_.size(); }

private:
    void forget_before(std::deque<Clock::time_point>& times, Clock::time_point now) const;
    void make_room(Clock::time_point now);

    std::unordered_map<std::string, std::deque<Clock::time_point>> attempts_;  // the newest last, at most allowed_per_window
};

}  // namespace hrr::gateway
