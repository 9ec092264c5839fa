#pragma once
// systemd's notify protocol (Type=notify; the unit's NotifyAccess=all, since
// hrr-gateway runs under mpirun under hrr-launch): READY=1 once the gateway
// is listening for the remote or its link is up, WATCHDOG=1 at half the
// unit's WatchdogSec= from the io thread (a stuck io thread stops the pings),
// STATUS= with the link's state, STOPPING=1 at the end. Without
// NOTIFY_SOCKET, or in a build without libsystemd, it does nothing.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <functional>
#include <string>

#include "common/concurrency/callback_guard.hpp"

namespace hrr::gateway {

class ServiceNotifier {
public:
    // `ready` says whether the gateway is ready now; `status` a short line for `systemctl status`.
    ServiceNotifier(boost::asio::io_context& io, std::function<bool()> ready, std::function<std::string()> status);
    void start();
    void stopping();
    static bool under_systemd();

private:
    void tick();
    boost::asio::steady_timer timer_;
    std::function<bool()> ready_;
    std::function<std::string()> status_;
    std::chrono::microseconds period_{std::chrono::seconds(1)};
    bool watchdog_ = false, said_ready_ = false, stopped_ = false;
    CallbackGuard guard_;  // last: revoked first, before the timer goes
};

}  // namespace hrr::gateway
