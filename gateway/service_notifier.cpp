#include "gateway/service_notifier.hpp"

#include <spdlog/spdlog.h>

#include <cstdlib>

#ifdef HRR_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

namespace hrr::gateway {

namespace {
void notify(const std::string& state) {
#ifdef HRR_HAVE_SYSTEMD
    if (sd_notify(0, state.c_str()) < 0) spdlog::debug("sd_notify({}) failed", state);
#else
    (void)state;
#endif
}
}  // namespace

bool ServiceNotifier::under_systemd() {
#ifdef HRR_HAVE_SYSTEMD
    return std::getenv("NOTIFY_SOCKET") != nullptr;
#else
    return false;
#endif
}

ServiceNotifier::ServiceNotifier(boost::asio::io_context& io, std::function<bool()> ready, std::function<std::string()> status)
    : timer_(io), ready_(std::move(ready)), status_(std::move(status)) {
#ifdef HRR_HAVE_SYSTEMD
    // hrr-launch drops WATCHDOG_PID (systemd set it to hrr-launch's pid), so the check of it passes here.
    std::uint64_t usec = 0;
    if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
        watchdog_ = true;
        period_ = std::chrono::microseconds(usec / 2);
    }
#endif
}

void ServiceNotifier::start() {
    if (!under_systemd()) return;
    tick();
}

void ServiceNotifier::tick() {
    if (stopped_) return;
    std::string state = "STATUS=" + status_();
    if (!said_ready_ && ready_()) {
        said_ready_ = true;
        state += "\nREADY=1";
    }
    if (watchdog_) state += "\nWATCHDOG=1";
    notify(state);
    timer_.expires_after(std::min<std::chrono::microseconds>(period_, std::chrono::seconds(1)));
    timer_.async_wait(guard_.wrap([this](const boost::system::error_code& ec) {
        if (!ec) tick();
    }));
}

void ServiceNotifier::stopping() {
    if (stopped_) return;
    stopped_ = true;
    timer_.cancel();
    if (under_systemd()) notify("STOPPING=1");
}

}  // namespace hrr::gateway
