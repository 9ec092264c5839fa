#pragma once
// Either side may open the link (PROTOCOL.md §1): a Listener accepts, a
// Connector dials and retries until the peer is there. Both hand over a
// connected socket; what runs on it is the Session's business.

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "common/net/host_port.hpp"
#include "protocol/timer_service.hpp"

namespace hrr::protocol {

using hrr::HostPort;
using hrr::parse_host_port;

class Listener : public std::enable_shared_from_this<Listener> {
public:
    using tcp = boost::asio::ip::tcp;
    using AcceptHandler = std::function<void(tcp::socket)>;

    // Binds at once (throws boost::system::system_error when it cannot), so a
    // daemon reports a taken port before it claims to be ready. When accept
    // fails (no file descriptors left), it waits 50 ms, doubling to 2 s, and
    // logs the first failure of each run of them.
    Listener(boost::asio::io_context& io, const HostPort& where, AcceptHandler on_accept);
    void start();
    void stop();
    std::uint16_t port() const { return port_; }

private:
    void accept_next();
    void back_off(const boost::system::error_code& ec);
    boost::asio::io_context& io_;
    tcp::acceptor acceptor_;
    AcceptHandler on_accept_;
    std::uint16_t port_ = 0;
    // Out of file descriptors (EMFILE) or similar: accept again later, not at once, and say so once.
    boost::asio::steady_timer retry_timer_;
    std::chrono::milliseconds backoff_{0};
};

class Connector : public std::enable_shared_from_this<Connector> {
public:
    using tcp = boost::asio::ip::tcp;
    using ConnectHandler = std::function<void(tcp::socket)>;
    using GiveUpHandler = std::function<void(const std::string& why)>;

    // How long to wait before the next attempt, asked after each failed one (a fixed interval, a backoff).
    using RetryWait = std::function<std::chrono::milliseconds()>;
    using FailureHandler = std::function<void(const std::string& why)>;

    // Tries every `retry_interval` until connected; gives up after `give_up_after` (0: never).
    Connector(boost::asio::io_context& io, HostPort where, std::chrono::milliseconds retry_interval,
              std::chrono::milliseconds give_up_after, ConnectHandler on_connect, GiveUpHandler on_give_up);
    // Waits `retry_wait()` between attempts, on `timers`; never gives up.
    Connector(boost::asio::io_context& io, HostPort where, RetryWait retry_wait, ConnectHandler on_connect,
              TimerService& timers = TimerService::steady());
    // Each attempt that failed, and why (optional; before start()).
    void on_failed_attempt(FailureHandler handler) { on_failure_ = std::move(handler); }
    // The first attempt after `first_wait`.
    void start(std::chrono::milliseconds first_wait = std::chrono::milliseconds(0));
    void stop();
    int attempts() const { return attempts_; }

private:
    void attempt();
    void retry_later(const std::string& why);
    boost::asio::io_context& io_;
    HostPort where_;
    RetryWait retry_wait_;
    std::chrono::milliseconds give_up_after_;
    std::chrono::steady_clock::time_point started_;
    ConnectHandler on_connect_;
    GiveUpHandler on_give_up_;
    FailureHandler on_failure_;
    tcp::resolver resolver_;
    std::unique_ptr<tcp::socket> socket_;
    std::unique_ptr<LinkTimer> timer_;
    int attempts_ = 0;
    bool stopped_ = false;
};

}  // namespace hrr::protocol
