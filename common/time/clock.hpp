#pragma once
// The time a part reads, injected: the steady clock in the programs, a test's own clock in the tests, so
// that a 30 s timeout is tested in microseconds and a loaded machine cannot make it flaky.

#include <chrono>
#include <functional>

namespace hrr {

using SteadyClock = std::chrono::steady_clock;
using NowFunction = std::function<SteadyClock::time_point()>;

inline NowFunction steady_now() {
    return [] { return SteadyClock::now(); };
}

// A clock that moves only when told to (tests).
class ManualClock {
public:
    explicit ManualClock(SteadyClock::time_point start = SteadyClock::time_point{} + std::chrono::hours(1)) : now_(start) {}
    SteadyClock::time_point now() const { return now_; }
    void advance(SteadyClock::duration by) { now_ += by; }
    // Reads this clock; it must outlive what it is given to.
    NowFunction function() {
        return [this] { return now_; };
    }

private:
    SteadyClock::time_point now_;
};

}  // namespace hrr
