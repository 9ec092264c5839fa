#include "gateway/remote_link.hpp"

#include <boost/asio/connect.hpp>
#include <spdlog/spdlog.h>

#include "protocol/tls.hpp"

namespace hrr::gateway {

namespace asio = boost::asio;
using namespace protocol;

const char* to_string(LinkState state) {
    switch (state) {
        case LinkState::connecting: return "connecting";
        case LinkState::up: return "up";
        case LinkState::down: return "down";
    }
    return "?";
}

RemoteLink::RemoteLink(asio::io_context& io, const config::RemoteConfig& remote, Handlers handlers)
    : io_(io),
      remote_(remote),
      handlers_(std::move(handlers)),
      backoff_(std::chrono::milliseconds(remote.reconnect_ms[0]), std::chrono::milliseconds(remote.reconnect_ms[1])),
      retry_timer_(io) {
    if (remote_.tls) tls_ = make_tls_context({remote_.tls->cert_file, remote_.tls->key_file, remote_.tls->ca_file});
}

RemoteLink::~RemoteLink() { guard_.revoke(); }

SessionOptions RemoteLink::session_options() const {
    SessionOptions o;
    o.hello = Hello{Role::client, 1, 1, all_codecs_mask, default_max_payload, "hrr-gateway/0.1"};
    o.ping_interval = std::chrono::milliseconds(remote_.heartbeat_ms);
    // remote.timeout_ms as CONFIG.md names it: that long with no byte from the remote (heartbeats answered
    // every heartbeat_ms included), and the link is down.
    o.idle_timeout = std::chrono::milliseconds(remote_.timeout_ms);
    o.handshake_timeout = std::chrono::milliseconds(std::max(remote_.timeout_ms, 1000));
    if (remote_.tls) o.tls_server_name = remote_.tls->server_name;
    return o;
}

void RemoteLink::start() {
    if (remote_.role == config::LinkRole::listen) {
        listener_ = std::make_shared<Listener>(io_, remote_.address, guard_.wrap([this](asio::ip::tcp::socket s) {
            if (session_) {
                // One remote at a time: a second is told so, after its HELLO would have been useless.
                auto refused = Session::create(std::move(s), tls_, true, session_options());
                refused->refuse({ErrorCode::shutting_down, "this gateway already has its remote"});
                return;
            }
            serve(std::move(s), true);
        }));
        listener_->start();
        spdlog::info("waiting for the remote on {}:{}", remote_.address.host, listener_->port());
    } else {
        dial();
    }
}

void RemoteLink::stop() {
    stopped_ = true;
    retry_timer_.cancel();
    if (listener_) listener_->stop();
    if (dialling_) {
        boost::system::error_code ignored;
        dialling_->close(ignored);
    }
    if (session_) session_->close(0);
}

void RemoteLink::dial() {
    if (stopped_) return;
    state_ = LinkState::connecting;
    auto resolver = std::make_shared<asio::ip::tcp::resolver>(io_);
    dialling_ = std::make_shared<asio::ip::tcp::socket>(io_);
    resolver->async_resolve(
        remote_.address.host, std::to_string(remote_.address.port),
        guard_.wrap([this, resolver](const boost::system::error_code& ec, asio::ip::tcp::resolver::results_type results) {
            if (stopped_) return;
            if (ec) {
                spdlog::warn("cannot resolve {}: {}", remote_.address.host, ec.message());
                return dial_later();
            }
            auto socket = dialling_;
            asio::async_connect(*socket, results, guard_.wrap([this, socket](const boost::system::error_code& e, const asio::ip::tcp::endpoint&) {
                if (stopped_) return;
                if (e) return dial_later();
                socket->set_option(asio::ip::tcp::no_delay(true));
                serve(std::move(*socket), false);
            }));
        }));
}

void RemoteLink::dial_later() {
    if (stopped_ || remote_.role != config::LinkRole::connect) return;
    const auto wait = backoff_.next();
    retry_timer_.expires_after(wait);
    retry_timer_.async_wait(guard_.wrap([this](const boost::system::error_code& ec) {
        if (!ec) dial();
    }));
}

void RemoteLink::serve(asio::ip::tcp::socket socket, bool accepted) {
    session_ = Session::create(std::move(socket), tls_, accepted, session_options());
    session_->on_message(guard_.wrap([this](Session& s, Message&& m) {
        if (std::holds_alternative<Hello>(m)) {
            state_ = LinkState::up;
            ++connects_;
            backoff_.reset();
            spdlog::info("link up: {} ({})", s.peer_address(), std::get<Hello>(m).software);
            if (handlers_.up) handlers_.up();
            return;
        }
        if (handlers_.message) handlers_.message(std::move(m));
    }));
    session_->on_closed(guard_.wrap([this](Session& s, const CloseReason& why) {
        const auto c = s.counters();
        bytes_in_closed_ += c.bytes_in;
        bytes_out_closed_ += c.bytes_out;
        const bool was_up = state_ == LinkState::up;
        session_.reset();
        state_ = stopped_ ? LinkState::down : (remote_.role == config::LinkRole::connect ? LinkState::connecting : LinkState::down);
        if (was_up) spdlog::warn("link down: {}", why.error ? why.error->text : why.detail);
        if (handlers_.down) handlers_.down(why);
        dial_later();
    }));
    session_->start();
}

void RemoteLink::send(Message message) {
    if (session_ && state_ == LinkState::up) session_->send(std::move(message));
}

LinkCounters RemoteLink::counters() const {
    LinkCounters c;
    c.state = state_;
    c.connects = connects_;
    c.bytes_in = bytes_in_closed_;
    c.bytes_out = bytes_out_closed_;
    if (session_) {
        const auto s = session_->counters();
        c.bytes_in += s.bytes_in;
        c.bytes_out += s.bytes_out;
        if (s.last_rtt) c.rtt_ms = std::chrono::duration<double, std::milli>(*s.last_rtt).count();
        c.peer = session_->peer_address();
    }
    return c;
}

}  // namespace hrr::gateway
