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
// manual clock passes the deadline, the Asio timer is cancelled on that executor and the waits end with
// success; `generation` keeps a late cancel from ending a wait armed after the decision.
struct ManualTimerState {
    explicit ManualTimerState(const boost::asio::any_io_executor& executor) : timer(executor, TimerService::Clock::time_point::max()) {}
    boost::asio::steady_timer timer;
    // Under the service's mutex:
    TimerService::Clock::time_point deadline{};
    std::size_t waits = 0;
    std::uint64_t generation = 0;
    bool due = false;  // the waits pending end with success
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
            state_->deadline = service_.now_ + after;
            state_->due = false;
            ++state_->generation;
        }
        state_->timer.cancel();  // as Asio's expires_after: a pending wait ends, aborted
        service_.changed_.notify_all();
    }
    void async_wait(Handler handler) override {
        bool already_due = false;
        {
            std::lock_guard lock(service_.mutex_);
            ++state_->waits;
            already_due = state_->deadline <= service_.now_;
        }
        state_->timer.async_wait([state = state_, &service = service_, handler = std::move(handler)](const boost::system::error_code&) {
            bool succeeded = false;
            {
                std::lock_guard lock(service.mutex_);
                --state->waits;
                succeeded = state->due;
                if (state->waits == 0) state->due = false;
            }
            service.changed_.notify_all();
            handler(succeeded ? boost::system::error_code() : boost::asio::error::operation_aborted);
        });
        service_.changed_.notify_all();
        if (already_due) service_.fire(state_);
    }
    void cancel() override {
        {
            std::lock_guard lock(service_.mutex_);
            state_->due = false;
            ++state_->generation;
        }
        state_->timer.cancel();
    }

private:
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

void ManualTimerService::fire(const std::shared_ptr<ManualTimerState>& state) {
    std::uint64_t generation = 0;
    {
        std::lock_guard lock(mutex_);
        if (state->waits == 0 || state->due) return;
        state->due = true;
        generation = state->generation;
    }
    boost::asio::post(state->timer.get_executor(), [state, generation, this] {
        {
            std::lock_guard lock(mutex_);
            if (state->generation != generation) return;  // re-armed or cancelled since
        }
        state->timer.cancel();
    });
}

std::size_t ManualTimerService::waiting_locked() {
    std::size_t n = 0;
    std::erase_if(timers_, [](const std::weak_ptr<ManualTimerState>& t) { return t.expired(); });
    for (const auto& weak : timers_)
        if (const auto t = weak.lock()) n += t->waits;
    return n;
}

bool ManualTimerService::wait_until_waiting(std::size_t count, std::chrono::milliseconds limit, bool exactly) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, limit, [&] { return exactly ? waiting_locked() == count : waiting_locked() >= count; });
}

void ManualTimerService::advance(Clock::duration by) {
    std::vector<std::shared_ptr<ManualTimerState>> due;
    {
        std::lock_guard lock(mutex_);
        now_ += by;
        for (const auto& weak : timers_)
            if (const auto t = weak.lock(); t && t->waits > 0 && !t->due && t->deadline <= now_) due.push_back(t);
    }
    for (const auto& t : due) fire(t);
    changed_.notify_all();
}

}  // namespace hrr::protocol
