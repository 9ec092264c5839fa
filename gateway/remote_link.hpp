#pragma once
// The gateway's end of the one funneled link (CONFIG.md `remote`): the HRR/1
// client role over TCP or TLS, dialling out (`connect`, with capped, jittered
// backoff between attempts) or accepting (`listen`, one remote at a time),
// its sockets from protocol::LinkOpener as the render server's and the probe's.
// It says when the link is up (the server's HELLO arrived) and down, and
// hands over every other message; what to ask for is the caller's business.
//
// Listening, several connections may be in their handshakes at once (at most
// max_attempts): the first whose HELLO comes through is the link, the others
// are closed. A full set closes its oldest, so that a storm of connections that
// never say HELLO (a scanner, a remote reconnecting in a loop) cannot keep the
// real remote out for a handshake timeout. While the link is up, others are
// refused. Attempts that end before HELLO are counted, and logged at most
// once a second with how many there were.
//
// Threads: one io_context thread runs it and every handler it calls.

#include <boost/asio/io_context.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/cli/log_throttle.hpp"
#include "common/concurrency/callback_guard.hpp"
#include "common/config/cluster_config.hpp"
#include "gateway/backoff.hpp"
#include "gateway/link_counters.hpp"
#include "protocol/endpoint.hpp"
#include "protocol/link_opener.hpp"
#include "protocol/session.hpp"

namespace hrr::gateway {

class RemoteLink {
public:
    struct Handlers {
        std::function<void()> up;                                   // send what a new link needs
        std::function<void(protocol::Message&&)> message;
        std::function<void(const protocol::CloseReason&)> down;
    };
    // `timers`: the clock and timers of its timeouts, heartbeats and backoff (a test's own, or the steady clock's).
    RemoteLink(boost::asio::io_context& io, const config::RemoteConfig& remote, Handlers handlers,
               protocol::TimerService& timers = protocol::TimerService::steady());
    ~RemoteLink();

    void start();
    // BYE on an open link; no more connections.
    void stop();
    // Dropped when the link is not up.
    void send(protocol::Message message);
    bool up() const { return state_ == LinkState::up; }
    LinkCounters counters() const;
    // Listening: the port (the one the system chose for port 0).
    std::optional<std::uint16_t> listening_port() const;

    static constexpr std::size_t max_attempts = 8;  // listening: connections in their handshakes at once

private:
    void dial_later();
    void accept(boost::asio::ip::tcp::socket socket);
    void drop(const std::shared_ptr<protocol::Session>& attempt, protocol::ProtocolError why);
    void serve(boost::asio::ip::tcp::socket socket, bool accepted);
    void on_hello(protocol::Session& session, const protocol::Hello& hello);
    void on_session_closed(protocol::Session& session, const protocol::CloseReason& why);
    void note_failed_attempt(const protocol::Session& session, const protocol::CloseReason& why);
    static std::string more_since(std::uint64_t held_back);
    protocol::SessionOptions session_options() const;

    boost::asio::io_context& io_;
    config::RemoteConfig remote_;
    Handlers handlers_;
    protocol::TimerService& timers_;
    std::shared_ptr<boost::asio::ssl::context> tls_;
    std::shared_ptr<Backoff> backoff_;  // shared with the opener's dialling
    std::unique_ptr<protocol::LinkOpener> opener_;
    std::shared_ptr<protocol::Session> session_;                // the link, once its HELLO came
    std::vector<std::shared_ptr<protocol::Session>> attempts_;  // before HELLO, oldest first: dialling, one; listening, at most max_attempts
    std::vector<std::shared_ptr<protocol::Session>> dropping_;  // attempts this side closed, until their close handlers ran
    LinkState state_ = LinkState::connecting;
    bool stopped_ = false;
    std::uint64_t bytes_in_closed_ = 0, bytes_out_closed_ = 0;  // of sessions that ended
    std::uint64_t connects_ = 0, failed_attempts_ = 0, refused_ = 0;
    LogThrottle failure_log_, refusal_log_;
    CallbackGuard guard_;
};

}  // namespace hrr::gateway
