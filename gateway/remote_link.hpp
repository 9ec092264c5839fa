#pragma once
// The gateway's end of the one funneled link (CONFIG.md `remote`): the HRR/1
// client role over TCP or TLS, dialling out (`connect`, with capped, jittered
// backoff between attempts) or accepting (`listen`, one remote at a time).
// It says when the link is up (the server's HELLO arrived) and down, and
// hands over every other message; what to ask for is the caller's business.
//
// Threads: one io_context thread runs it and every handler it calls.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <memory>
#include <string>

#include "common/concurrency/callback_guard.hpp"
#include "common/config/cluster_config.hpp"
#include "gateway/backoff.hpp"
#include "protocol/endpoint.hpp"
#include "protocol/session.hpp"

namespace hrr::gateway {

enum class LinkState { connecting, up, down };
const char* to_string(LinkState state);

struct LinkCounters {
    LinkState state = LinkState::connecting;
    std::string peer;
    std::uint64_t bytes_in = 0;   // on the wire, TLS included, every connection since start
    std::uint64_t bytes_out = 0;
    std::optional<double> rtt_ms;
    std::uint64_t connects = 0;   // links established (the server's HELLO arrived)
};

class RemoteLink {
public:
    struct Handlers {
        std::function<void()> up;                                   // send what a new link needs
        std::function<void(protocol::Message&&)> message;
        std::function<void(const protocol::CloseReason&)> down;
    };
    RemoteLink(boost::asio::io_context& io, const config::RemoteConfig& remote, Handlers handlers);
    ~RemoteLink();

    void start();
    // BYE on an open link; no more connections.
    void stop();
    // Dropped when the link is not up.
    void send(protocol::Message message);
    bool up() const { return state_ == LinkState::up; }
    LinkCounters counters() const;

private:
    void dial();
    void dial_later();
    void serve(boost::asio::ip::tcp::socket socket, bool accepted);
    protocol::SessionOptions session_options() const;

    boost::asio::io_context& io_;
    config::RemoteConfig remote_;
    Handlers handlers_;
    std::shared_ptr<boost::asio::ssl::context> tls_;
    Backoff backoff_;
    boost::asio::steady_timer retry_timer_;
    std::shared_ptr<protocol::Listener> listener_;
    std::shared_ptr<boost::asio::ip::tcp::socket> dialling_;
    std::shared_ptr<protocol::Session> session_;
    LinkState state_ = LinkState::connecting;
    bool stopped_ = false;
    std::uint64_t bytes_in_closed_ = 0, bytes_out_closed_ = 0;  // of sessions that ended
    std::uint64_t connects_ = 0;
    CallbackGuard guard_;
};

}  // namespace hrr::gateway
