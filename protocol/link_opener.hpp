#pragma once
// Opens the HRR/1 link from whichever side the firewall allows: listens, or
// dials and keeps retrying until the peer is there (a fixed interval, or the
// caller's backoff). Hands over connected sockets and says whether we accepted
// them (TLS roles). The render server, the probe and the gateway's RemoteLink
// all open their link here.

#include <boost/asio/io_context.hpp>
#include <functional>
#include <memory>
#include <optional>

#include "common/concurrency/callback_guard.hpp"
#include "protocol/endpoint.hpp"

namespace hrr::protocol {

class LinkOpener {
public:
    using OnSocket = std::function<void(boost::asio::ip::tcp::socket, bool accepted)>;
    using RetryWait = Connector::RetryWait;
    using FailureHandler = Connector::FailureHandler;

    // Exactly one of listen and connect. Listening binds at once (throws if it cannot); dialling begins at once.
    LinkOpener(boost::asio::io_context& io, std::optional<HostPort> listen, std::optional<HostPort> connect, OnSocket on_socket,
               std::chrono::milliseconds retry_interval = std::chrono::milliseconds(500));
    // Dialling waits `retry_wait()` after each failed attempt, on `timers`; `failed` hears why each failed.
    LinkOpener(boost::asio::io_context& io, std::optional<HostPort> listen, std::optional<HostPort> connect, OnSocket on_socket,
               RetryWait retry_wait, FailureHandler failed = nullptr, TimerService& timers = TimerService::steady());
    // In connect mode, dial again after `after` (a session ended); in listen mode nothing to do.
    void reconnect(std::chrono::milliseconds after = std::chrono::milliseconds(0));
    // Stops listening and dialling; a socket that comes after is closed, never handed over.
    ~LinkOpener();
    LinkOpener(const LinkOpener&) = delete;
    LinkOpener& operator=(const LinkOpener&) = delete;
    void stop();
    // "listening on HOST:PORT" or "connecting to HOST:PORT": the line a daemon logs when ready.
    std::string describe() const;
    std::uint16_t listening_port() const { return listener_ ? listener_->port() : 0; }
    bool listening() const { return listen_.has_value(); }

private:
    boost::asio::io_context& io_;
    std::optional<HostPort> listen_, connect_;
    OnSocket on_socket_;
    RetryWait retry_wait_;
    FailureHandler failed_;
    TimerService& timers_;
    std::shared_ptr<Listener> listener_;
    std::shared_ptr<Connector> connector_;
    CallbackGuard guard_;  // the Listener and Connector may outlive this: their handlers call in through it
};

}  // namespace hrr::protocol
