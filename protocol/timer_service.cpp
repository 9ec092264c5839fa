#include "protocol/timer_service.hpp"

#include <boost/asio/error.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <vector>

namespace hrr::protocol {

namespace {

class SteadyLinkTimer final : public LinkTimer {
public:
    explicit SteadyLinkTimer(const boost::asio::any_io_executor& executor) : timer_(executor) {}
    void expires_after(Clock::duration after) override { timer_.expires_after(after); }
    void async_wait(Handler handler) override { timer_.async_wait(std::move(handler)); }
    void cancel() override { timer_.cancel(); }

private:
    boost::asio::steady_timer timer_;
};

class SteadyTimerService final : public TimerService {
public:
    Clock::time_point now() const override { return Clock::now(); }
    std::unique_ptr<LinkTimer> make_timer(const boost::asio::any_io_executor& executor) override {
        return std::make_unique<SteadyLinkTimer>(executor);
    }
};

}  // namespace

TimerService& TimerService::steady() {
    static SteadyTimerService service;
    return service;
}

// A manual timer's waits are an Asio timer's that never expires by itself: the io_context owns them, as
// it owns a real timer's (its end frees what they hold), and they run on the timer's executor. When the
// manual clock passes the deadline, the Asio timer is cancelled and the waits armed since the last
// expires_after() or cancel() (the same `generation`) end with success; a wait ended before, by either,
// ends aborted however late its handler runs. Every call on the Asio timer is made under the service's
// mutex: the test thread's clock and the timer's executor never touch it at once.
struct ManualTimerState {
    explicit ManualTimerState(const boost::asio::any_io_executor& executor) : timer(executor, TimerService::Clock::time_point::max()) {}
    boost::asio::steady_timer timer;
    // Under the service's mutex:
    TimerService::Clock::time_point deadline{};
    std::uint64_t generation = 1;        // bumped by expires_after() and cancel()
    std::uint64_t fired_generation = 0;  // the generation whose waits end with success (0: none)
    std::size_t live = 0;                // waits of this generation not yet fired
};

class ManualTimer final : public LinkTimer {
public:
    ManualTimer(ManualTimerService& service, const boost::asio::any_io_executor& executor)
        : service_(service), state_(std::make_shared<ManualTimerState>(executor)) {
        std::lock_guard lock(service_.mutex_);
        service_.timers_.push_back(state_);
    }
    ~ManualTimer() override { cancel(); }
    void expires_after(Clock::duration after) override {
        {
            std::lock_guard lock(service_.mutex_);
            end_generation_locked();
            state_->deadline = service_.now_ + after;
        }
        service_.changed_.notify_all();
    }
    void async_wait(Handler handler) override {
        {
            std::lock_guard lock(service_.mutex_);
            const std::uint64_t armed = state_->generation;
            ++state_->live;
            state_->timer.async_wait([state = state_, &service = service_, armed, handler = std::move(handler)](const boost::system::error_code&) {
                bool succeeded = false;
                {
                    std::lock_guard lock(service.mutex_);
                    succeeded = state->fired_generation == armed;
                }
                service.changed_.notify_all();
                handler(succeeded ? boost::system::error_code() : boost::asio::error::operation_aborted);
            });
            if (state_->deadline <= service_.now_) service_.fire_locked(*state_);
        }
        service_.changed_.notify_all();
    }
    void cancel() override {
        {
            std::lock_guard lock(service_.mutex_);
            end_generation_locked();
        }
        service_.changed_.notify_all();
    }

private:
    // The waits pending end, aborted (as Asio's expires_after and cancel end them).
    void end_generation_locked() {
        ++state_->generation;
        state_->live = 0;
        state_->timer.cancel();
    }
    ManualTimerService& service_;
    std::shared_ptr<ManualTimerState> state_;
};

TimerService::Clock::time_point ManualTimerService::now() const {
    std::lock_guard lock(mutex_);
    return now_;
}

std::unique_ptr<LinkTimer> ManualTimerService::make_timer(const boost::asio::any_io_executor& executor) {
    return std::make_unique<ManualTimer>(*this, executor);
}

void ManualTimerService::fire_locked(ManualTimerState& state) {
    if (state.live == 0) return;
    state.fired_generation = state.generation;
    state.live = 0;
    state.timer.cancel();  // its waits' handlers are posted, not run here
}

std::size_t ManualTimerService::waiting_locked() {
    std::size_t n = 0;
    std::erase_if(timers_, [](const std::weak_ptr<ManualTimerState>& t) { return t.expired(); });
    for (const auto& weak : timers_)
        if (const auto t = weak.lock()) n += t->live;
    return n;
}

bool ManualTimerService::wait_until_waiting(std::size_t count, std::chrono::milliseconds limit, bool exactly) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, limit, [&] { return exactly ? waiting_locked() == count : waiting_locked() >= count; });
}

void ManualTimerService::advance(Clock::duration by) {
    {
        std::lock_guard lock(mutex_);
        now_ += by;
        for (const auto& weak : timers_)
            if (const auto t = weak.lock(); t && t->deadline <= now_) fire_locked(*t);
    }
    changed_.notify_all();
}

}  // namespace hrr::protocol
