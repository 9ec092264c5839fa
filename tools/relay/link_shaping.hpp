#pragma once
// What a shaped link does to the bytes of one direction, with no I/O and an injected clock: a fixed
// one-way delay (each chunk leaves `delay` after it came in), a byte rate (a token bucket with a
// burst of one chunk's worth), and a bounded buffer (a full one stops the relay reading, so TCP's
// own flow control pushes back on the sender, as a slow link would).

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

namespace hrr::relay {

using Clock = std::chrono::steady_clock;

struct Shaping {
    std::chrono::microseconds delay{0};  // one way
    double bytes_per_second = 0;         // 0: no limit
    std::size_t buffer_bytes = 4 << 20;  // in flight inside the relay, per direction
};

class ShapedDirection {
public:
    explicit ShapedDirection(Shaping shaping) : shaping_(shaping) {}

    // Room for more input; false when the buffer is full (stop reading).
    bool has_room() const { return buffered_ < shaping_.buffer_bytes; }
    std::size_t room() const { return has_room() ? shaping_.buffer_bytes - buffered_ : 0; }
    void push(std::span<const std::uint8_t> bytes, Clock::time_point now);

    // When the next bytes may leave (nullopt: nothing is waiting); at or before `now` means at once.
    std::optional<Clock::time_point> next_due(Clock::time_point now) const;
    // What may leave now, at most `most` bytes (empty when nothing may yet); charged to the rate.
    std::vector<std::uint8_t> take(Clock::time_point now, std::size_t most = 64 * 1024);
    std::size_t buffered() const { return buffered_; }

private:
    struct Chunk {
        Clock::time_point due;  // came in + delay
        std::vector<std::uint8_t> bytes;
        std::size_t sent = 0;
    };
    void refill(Clock::time_point now) const;

    Shaping shaping_;
    std::deque<Chunk> chunks_;
    std::size_t buffered_ = 0;
    mutable double tokens_ = 0;  // bytes the rate allows now
    mutable std::optional<Clock::time_point> refilled_;
};

}  // namespace hrr::relay
