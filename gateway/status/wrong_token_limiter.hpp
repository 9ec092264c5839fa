#pragma once
// CONFIG.md §5: an address that presented 10 wrong tokens in the last minute
// gets 429 from the 11th request on, until the minute has passed; the right
// token is served all the same (the lockout is not reset by it). A user who
// mistyped the token is back within the minute. What it does not do: a
// guesser who reads the answers can tell the right token's 200 from the
// 429s, so it is the token's randomness that protects (docs/operations.md
// makes it of 32 random bytes; the loader refuses fewer than 16 characters),
// and the 429s say in the log and to monitoring that someone is guessing.
// Keyed by the peer's address as the socket has it (an IPv6 guesser with a
// /64 has many). The time comes from the caller, so the minute is tested
// without waiting for one, and the addresses it remembers are bounded (a
// flood from many addresses evicts the quietest, never grows the gateway).
// Not thread-safe: StatusRoutes holds it under a lock.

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
    // True when this try is the one that locks the address out (the 10th in the window).
    bool note_wrong(const std::string& address, Clock::time_point now);
    std::size_t addresses() const { return attempts_.size(); }

private:
    void forget_before(std::deque<Clock::time_point>& times, Clock::time_point now) const;
    void make_room(Clock::time_point now);

    std::unordered_map<std::string, std::deque<Clock::time_point>> attempts_;  // the newest last, at most allowed_per_window
};

}  // namespace hrr::gateway
