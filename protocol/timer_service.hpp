#pragma once
// The clock and the timers a link's timeouts run on (the handshake, idle, write and close timeouts, the
// heartbeat, the backoff between attempts): Asio's steady timers in the programs, a clock the test moves
// in the tests, so that a 30 s handshake timeout or a 5 s idle timeout is tested in microseconds over real
// sockets, and a loaded machine cannot make it flaky.

#include <boost/asio/any_io_executor.hpp>
#include <boost/system/error_code.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <condition_variable>
#include <mutex>
#include <vector>

namespace hrr::protocol {

class LinkTimer {
public:
    using Clock = std::chrono::steady_clock;
    using Handler = std::function<void(const boost::system::error_code&)>;
    virtual ~LinkTimer() = default;
    // As Asio's timers: a wait still pending ends with operation_aborted; the handler runs on the
    // timer's executor, never inside these calls.
    virtual void expires_after(Clock::duration after) = 0;
    virtual void async_wait(Handler handler) = 0;
    virtual void cancel() = 0;
};

class TimerService {
public:
    using Clock = std::chrono::steady_clock;
    virtual ~TimerService() = default;
    virtual Clock::time_point now() const = 0;
    virtual std::unique_ptr<LinkTimer> make_timer(const boost::asio::any_io_executor& executor) = 0;
    // The steady clock and Asio's timers on it.
    static TimerService& steady();
};

struct ManualTimerState;

// Moves only when advance() is called; any thread may call it. Made before the io_context its timers run
// on, and gone after it.
class ManualTimerService final : public TimerService {
public:
    ManualTimerService() = default;
    ManualTimerService(const ManualTimerService&) = delete;
    ManualTimerService& operator=(const ManualTimerService&) = delete;
    Clock::time_point now() const override;
    std::unique_ptr<LinkTimer> make_timer(const boost::asio::any_io_executor& executor) override;
    // The clock `by` later: every wait due by then ends with success, on its timer's executor.
    void advance(Clock::duration by);
    // Until at least `count` waits are pending (what the test moves the clock for has armed its timers),
    // or `limit` of real time passed: false then. `exactly`: until just `count` are.
    bool wait_until_waiting(std::size_t count, std::chrono::milliseconds limit, bool exactly = false);

private:
    friend class ManualTimer;
    void fire_locked(ManualTimerState& state);
    std::size_t waiting_locked();
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    Clock::time_point now_ = Clock::time_point{} + std::chrono::hours(1);
    std::vector<std::weak_ptr<ManualTimerState>> timers_;
};

}  // namespace hrr::protocol
