#include "gateway/remote_link.hpp"

#include <algorithm>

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

RemoteLink::RemoteLink(asio::io_context& io, const config::RemoteConfig& remote, Handlers handlers, TimerService& timers)
    : io_(io),
      remote_(remote),
      handlers_(std::move(handlers)),
      timers_(timers),
      backoff_(std::make_shared<Backoff>(std::chrono::milliseconds(remote.reconnect_ms[0]), std::chrono::milliseconds(remote.reconnect_ms[1]))) {
    if (remote_.tls) tls_ = make_tls_context({remote_.tls->cert_file, remote_.tls->key_file, remote_.tls->ca_file});
}

RemoteLink::~RemoteLink() {
    guard_.revoke();
    opener_.reset();  // no socket reaches this any more
}

SessionOptions RemoteLink::session_options() const {
    SessionOptions o;
    o.hello = Hello{Role::client, 1, 1, all_codecs_mask, default_max_payload, "hrr-gateway/0.1"};
    o.ping_interval = std::chrono::milliseconds(remote_.heartbeat_ms);
    // remote.timeout_ms as CONFIG.md names it: that long with no byte from the remote (heartbeats answered
    // every heartbeat_ms included), and the link is down.
    o.idle_timeout = std::chrono::milliseconds(remote_.timeout_ms);
    o.handshake_timeout = std::chrono::milliseconds(std::max(remote_.timeout_ms, 1000));
    if (remote_.tls) o.tls_server_name = remote_.tls->server_name;
    o.quiet_before_hello = true;  // note_failed_attempt says it, a line a second at most
    o.timers = &timers_;
    return o;
}

void RemoteLink::start() {
    const bool listen = remote_.role == config::LinkRole::listen;
    auto on_socket = guard_.wrap([this](asio::ip::tcp::socket s, bool accepted) {
        if (stopped_) return;
        if (accepted) return accept(std::move(s));
        serve(std::move(s), false);
    });
    // Dialling: the backoff's next wait after each failed attempt (reset once a link is up).
    opener_ = std::make_unique<LinkOpener>(
        io_, listen ? std::optional(remote_.address) : std::nullopt, listen ? std::nullopt : std::optional(remote_.address), std::move(on_socket),
        [backoff = backoff_] { return backoff->next(); },
        guard_.wrap([](const std::string& why) {
            if (why.starts_with("cannot resolve")) spdlog::warn("{}", why);
        }),
        timers_);
    if (listen) spdlog::info("waiting for the remote on {}:{}", remote_.address.host, opener_->listening_port());
}

void RemoteLink::accept(asio::ip::tcp::socket socket) {
    if (session_) {
        // One remote at a time: a second is told so, after its HELLO would have been useless.
        ++refused_;
        auto refused = Session::create(std::move(socket), tls_, true, session_options());
        if (const auto held_back = refusal_log_.admit(timers_.now()))
            spdlog::warn("refused a connection from {}: the link is up{}", refused->peer_address(), more_since(*held_back));
        refused->refuse({ErrorCode::shutting_down, "this gateway already has its remote"});
        return;
    }
    if (attempts_.size() >= max_attempts) {
        // The oldest has had the longest to say HELLO; the real remote is likelier among the newer.
        drop(attempts_.front(), {ErrorCode::timeout, "no HELLO yet, and newer connections are waiting"});
        attempts_.erase(attempts_.begin());
    }
    serve(std::move(socket), true);
}

// Closed by this side before its HELLO; kept until its close handler has counted its bytes, so that the
// link's byte counters never go down.
void RemoteLink::drop(const std::shared_ptr<Session>& attempt, ProtocolError why) {
    attempt->drop(std::move(why));
    dropping_.push_back(attempt);
}

std::optional<std::uint16_t> RemoteLink::listening_port() const {
    if (!opener_ || !opener_->listening()) return std::nullopt;
    return opener_->listening_port();
}

void RemoteLink::stop() {
    stopped_ = true;
    if (opener_) opener_->stop();
    if (session_) session_->close(0);
    for (const auto& a : attempts_) drop(a, {ErrorCode::shutting_down, "the gateway stops"});
    attempts_.clear();
}

void RemoteLink::dial_later() {
    if (stopped_ || remote_.role != config::LinkRole::connect || !opener_) return;
    state_ = LinkState::connecting;
    opener_->reconnect(backoff_->next());
}

void RemoteLink::serve(asio::ip::tcp::socket socket, bool accepted) {
    auto session = Session::create(std::move(socket), tls_, accepted, session_options());
    session->on_message(guard_.wrap([this](Session& s, Message&& m) {
        if (const auto* hello = std::get_if<Hello>(&m)) return on_hello(s, *hello);
        if (session_.get() == &s && handlers_.message) handlers_.message(std::move(m));
    }));
    session->on_closed(guard_.wrap([this](Session& s, const CloseReason& why) { on_session_closed(s, why); }));
    attempts_.push_back(session);
    session->start();
}

void RemoteLink::on_hello(Session& s, const Hello& hello) {
    const auto it = std::find_if(attempts_.begin(), attempts_.end(), [&](const auto& a) { return a.get() == &s; });
    if (it == attempts_.end() || session_) return;  // dropped already; its close is on its way
    session_ = *it;
    attempts_.erase(it);
    for (const auto& other : attempts_) drop(other, {ErrorCode::shutting_down, "another connection became the link"});
    attempts_.clear();
    state_ = LinkState::up;
    ++connects_;
    backoff_->reset();
    spdlog::info("link up: {} ({})", s.peer_address(), hello.software);
    if (handlers_.up) handlers_.up();
}

void RemoteLink::on_session_closed(Session& s, const CloseReason& why) {
    const auto c = s.counters();
    bytes_in_closed_ += c.bytes_in;
    bytes_out_closed_ += c.bytes_out;
    if (session_.get() != &s) {
        // Never got through its handshake, or lost the race to another (refused ones have no handler).
        std::erase_if(attempts_, [&](const auto& a) { return a.get() == &s; });
        std::erase_if(dropping_, [&](const auto& a) { return a.get() == &s; });
        if (!stopped_ && !s.peer_hello()) note_failed_attempt(s, why);
        if (!session_ && attempts_.empty()) {
            state_ = stopped_ || remote_.role == config::LinkRole::listen ? LinkState::down : LinkState::connecting;
            dial_later();
        }
        return;
    }
    session_.reset();
    state_ = stopped_ ? LinkState::down : (remote_.role == config::LinkRole::connect ? LinkState::connecting : LinkState::down);
    spdlog::warn("link down: {}", why.error ? why.error->text : why.detail);
    if (handlers_.down) handlers_.down(why);
    dial_later();
}

std::string RemoteLink::more_since(std::uint64_t held_back) {
    return held_back ? fmt::format(" ({} more since the last such line)", held_back) : std::string();
}

void RemoteLink::note_failed_attempt(const Session& s, const CloseReason& why) {
    ++failed_attempts_;
    if (const auto held_back = failure_log_.admit(timers_.now()))
        spdlog::warn("link attempt from {} failed before HELLO: {}{}{}", s.peer_address(), why.error ? why.error->text : why.detail,
                     why.error && !why.detail.empty() ? ": " + why.detail : std::string(), more_since(*held_back));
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
        c.queued_out_bytes = session_->queued_bytes();
    }
    for (const auto* list : {&attempts_, &dropping_})
        for (const auto& a : *list) {
            const auto s = a->counters();
            c.bytes_in += s.bytes_in;
            c.bytes_out += s.bytes_out;
        }
    c.failed_attempts = failed_attempts_;
    c.refused = refused_;
    return c;
}

}  // namespace hrr::gateway
