#include "protocol/timer_service.hpp"

#include <boost/asio/error.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <optional>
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

class ManualTimer final : public LinkTimer {
public:
    ManualTimer(ManualTimerService& service, boost::asio::any_io_executor executor) : service_(service), executor_(std::move(executor)) {
        std::lock_guard lock(service_.mutex_);
        service_.timers_.insert(this);
    }
    // A wait still pending is dropped, not run: its handler may hold what owns this timer (a session
    // holds itself alive through its own timers' handlers), and it is destroyed outside the lock.
    ~ManualTimer() override {
        std::vector<Handler> dropped;
        {
            std::lock_guard lock(service_.mutex_);
            service_.timers_.erase(this);
            dropped.swap(waiting_);
        }
        service_.changed_.notify_all();
    }
    std::vector<Handler> take_waiting_locked() {
        std::vector<Handler> taken;
        taken.swap(waiting_);
        return taken;
    }
    void expires_after(Clock::duration after) override {
        std::lock_guard lock(service_.mutex_);
        abort_locked();
        deadline_ = service_.now_ + after;
        service_.changed_.notify_all();
    }
    void async_wait(Handler handler) override {
        std::lock_guard lock(service_.mutex_);
        if (deadline_ <= service_.now_) return post(std::move(handler), {});
        waiting_.push_back(std::move(handler));
        service_.changed_.notify_all();
    }
    std::size_t waiting() const { return waiting_.size(); }
    void cancel() override {
        std::lock_guard lock(service_.mutex_);
        abort_locked();
        service_.changed_.notify_all();
    }
    // With the service's mutex held: the waits due by `now` end.
    void fire_if_due_locked(Clock::time_point now) {
        if (deadline_ > now) return;
        for (Handler& h : waiting_) post(std::move(h), {});
        waiting_.clear();
    }

private:
    void abort_locked() {
        for (Handler& h : waiting_) post(std::move(h), boost::asio::error::operation_aborted);
        waiting_.clear();
    }
    void post(Handler handler, boost::system::error_code ec) {
        boost::asio::post(executor_, [handler = std::move(handler), ec] { handler(ec); });
    }

    ManualTimerService& service_;
    boost::asio::any_io_executor executor_;
    Clock::time_point deadline_{};
    std::vector<Handler> waiting_;
};

// What still waits is dropped (sessions that were never closed hold themselves alive through it); the
// handlers are destroyed outside the lock, as the timers they free leave the set.
ManualTimerService::~ManualTimerService() {
    std::vector<LinkTimer::Handler> dropped;
    {
        std::lock_guard lock(mutex_);
        for (ManualTimer* t : timers_)
            for (auto& h : t->take_waiting_locked()) dropped.push_back(std::move(h));
    }
    dropped.clear();
}

TimerService::Clock::time_point ManualTimerService::now() const {
    std::lock_guard lock(mutex_);
    return now_;
}

std::unique_ptr<LinkTimer> ManualTimerService::make_timer(const boost::asio::any_io_executor& executor) {
    return std::make_unique<ManualTimer>(*this, executor);
}

std::size_t ManualTimerService::waiting_locked() const {
    std::size_t n = 0;
    for (const ManualTimer* t : timers_) n += t->waiting();
    return n;
}

bool ManualTimerService::wait_until_waiting(std::size_t count, std::chrono::milliseconds limit, bool exactly) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, limit, [&] { return exactly ? waiting_locked() == count : waiting_locked() >= count; });
}

void ManualTimerService::advance(Clock::duration by) {
    std::lock_guard lock(mutex_);
    now_ += by;
    for (ManualTimer* t : timers_) t->fire_if_due_locked(now_);
    changed_.notify_all();
}

}  // namespace hrr::protocol
