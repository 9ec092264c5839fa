#include "protocol/session.hpp"

#include "common/net/host_port.hpp"
#include "common/net/tcp_wire_bytes.hpp"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/ssl/host_name_verification.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <spdlog/spdlog.h>

namespace hrr::protocol {

namespace asio = boost::asio;
using boost::system::error_code;

std::shared_ptr<Session> Session::create(tcp::socket socket, std::shared_ptr<asio::ssl::context> tls, bool accepted,
                                         SessionOptions options) {
    return std::shared_ptr<Session>(new Session(std::move(socket), std::move(tls), accepted, std::move(options)));
}

namespace {
std::variant<asio::ip::tcp::socket, Session::TlsStream> make_stream(asio::ip::tcp::socket socket,
                                                                     const std::shared_ptr<asio::ssl::context>& tls) {
    if (tls) return std::variant<asio::ip::tcp::socket, Session::TlsStream>(std::in_place_index<1>, std::move(socket), *tls);
    return std::variant<asio::ip::tcp::socket, Session::TlsStream>(std::in_place_index<0>, std::move(socket));
}
std::string describe(const asio::ip::tcp::socket& socket) {
    error_code ec;
    const auto endpoint = socket.remote_endpoint(ec);
    if (ec) return "(unconnected)";
    return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}
}  // namespace

Session::Session(tcp::socket socket, std::shared_ptr<asio::ssl::context> tls, bool accepted, SessionOptions options)
    : strand_(asio::make_strand(socket.get_executor())),
      peer_address_(describe(socket)),
      stream_(make_stream(std::move(socket), tls)),
      accepted_(accepted),
      options_(std::move(options)),
      decoder_(options_.hello.max_payload, largest_opening_payload),
      state_(options_.hello.role),
      transport_ready_(!tls),
      timers_(options_.timers ? *options_.timers : TimerService::steady()),
      handshake_timer_(timers_.make_timer(strand_)),
      idle_timer_(timers_.make_timer(strand_)),
      ping_timer_(timers_.make_timer(strand_)),
      close_timer_(timers_.make_timer(strand_)),
      write_timer_(timers_.make_timer(strand_)) {}

Session::~Session() = default;

template <class F>
void Session::with_stream(F&& f) {
    std::visit(f, stream_);
}

std::uint64_t Session::now_ns() const {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(timers_.now().time_since_epoch()).count());
}

SessionCounters Session::counters() const {
    std::lock_guard lock(snapshot_mutex_);
    return counters_;
}

std::optional<Hello> Session::peer_hello() const {
    std::lock_guard lock(snapshot_mutex_);
    return peer_hello_snapshot_;
}

void Session::start() {
    asio::post(strand_, [self = shared_from_this()] {
        self->handshake_timer_->expires_after(self->options_.handshake_timeout);
        self->handshake_timer_->async_wait([self](const error_code& ec) {
            if (ec || self->closing_) return;
            const std::string ms = std::to_string(self->options_.handshake_timeout.count());
            if (!self->transport_ready_) {
                // A TLS handshake still in progress: no ERROR can be written without it.
                self->begin_close({ProtocolError{ErrorCode::timeout, "no TLS handshake within " + ms + " ms"}, false, ""}, std::nullopt);
                self->finish_close();
                return;
            }
            const ProtocolError error{ErrorCode::timeout, "no HELLO from the peer within " + ms + " ms"};
            self->begin_close({error, false, ""}, Error{error.code, error.text});
        });
        if (auto* tls = std::get_if<TlsStream>(&self->stream_)) {
            if (!self->accepted_ && !self->options_.tls_server_name.empty()) {
                // RFC 6066: SNI names a host, never an address; an address is matched against the certificate's IPs.
                if (!is_ip_literal(self->options_.tls_server_name))
                    SSL_set_tlsext_host_name(tls->native_handle(), self->options_.tls_server_name.c_str());
                tls->set_verify_callback(asio::ssl::host_name_verification(self->options_.tls_server_name));
            }
            tls->async_handshake(self->accepted_ ? asio::ssl::stream_base::server : asio::ssl::stream_base::client,
                                 asio::bind_executor(self->strand_, [self](const error_code& ec) {
                                     if (ec) {
                                         self->begin_close({ProtocolError{ErrorCode::authentication_failed,
                                                                          "TLS handshake failed: " + ec.message()},
                                                            false, ""},
                                                           std::nullopt);
                                         self->finish_close();
                                         return;
                                     }
                                     self->transport_ready_ = true;
                                     // Closing already (an ERROR waits in the queue): say it now that we can.
                                     if (self->closing_) self->write_next();
                                     else self->begin_protocol();
                                 }));
        } else {
            self->begin_protocol();
        }
    });
}

void Session::refuse(ProtocolError error) {
    asio::post(strand_, [self = shared_from_this(), error = std::move(error)] {
        if (std::holds_alternative<TlsStream>(self->stream_)) {
            // Refusing costs no handshake: a flood of TLS connections cannot make us do the work.
            self->begin_close({error, false, "refused before the TLS handshake"}, std::nullopt);
            self->finish_close();
            return;
        }
        self->begin_close({error, false, "refused"}, Error{error.code, error.text});
    });
}

void Session::drop(ProtocolError error) {
    asio::post(strand_, [self = shared_from_this(), error = std::move(error)] {
        self->begin_close({error, false, "dropped"}, std::nullopt);
        self->finish_close();
    });
}

void Session::begin_protocol() {
    if (closing_) return;
    enqueue(options_.hello);
    arm_idle_timer();
    arm_ping_timer();
    read_more();
}

void Session::read_more() {
    if (closing_) return;
    with_stream([self = shared_from_this()](auto& stream) {
        stream.async_read_some(asio::buffer(self->read_buffer_),
                               asio::bind_executor(self->strand_, [self](const error_code& ec, std::size_t n) {
                                   self->on_read(ec, n);
                               }));
    });
}

void Session::on_read(const error_code& ec, std::size_t n) {
    if (closing_) return;
    if (ec) {
        CloseReason reason;
        reason.sent_by_peer = true;
        if (!state_.handshake_done() || state_.in_frame())
            reason.error = ProtocolError{ErrorCode::malformed_payload, "connection ended mid-conversation"};
        reason.detail = ec.message();
        begin_close(std::move(reason), std::nullopt);
        finish_close();
        return;
    }
    {
        std::lock_guard lock(snapshot_mutex_);
        counters_.bytes_in += n;
    }
    count_wire_bytes();
    arm_idle_timer();
    std::span<const std::uint8_t> input(read_buffer_.data(), n);
    while (!closing_) {
        auto step = decoder_.decode(input);
        if (std::holds_alternative<NeedMoreBytes>(step)) break;
        if (auto* skipped = std::get_if<SkippedUnknown>(&step)) {
            spdlog::debug("{}: skipped unknown message type 0x{:02x} ({} bytes)", peer_address_, skipped->type,
                          skipped->payload_size);
            std::lock_guard lock(snapshot_mutex_);
            ++counters_.unknown_skipped;
            continue;
        }
        if (auto* error = std::get_if<ProtocolError>(&step)) {
            fail(*error);
            return;
        }
        handle_message(std::move(std::get<Message>(step)));
    }
    read_more();
}

void Session::handle_message(Message&& message) {
    if (auto error = state_.on_receive(message)) {
        begin_close({error, false, ""}, Error{error->code, error->text});
        return;
    }
    {
        std::lock_guard lock(snapshot_mutex_);
        ++counters_.messages_in;
    }
    if (const auto* hello = std::get_if<Hello>(&message)) {
        handshake_timer_->cancel();
        {
            std::lock_guard lock(snapshot_mutex_);
            peer_hello_snapshot_ = *hello;
        }
        // A first PING at once: the round-trip time is known before the first frame.
        if (options_.ping_interval.count() > 0) enqueue(Ping{++ping_nonce_, now_ns()});
    } else if (const auto* ping = std::get_if<Ping>(&message)) {
        enqueue(Pong{ping->nonce, ping->sender_time_ns, now_ns()});
        return;
    } else if (const auto* pong = std::get_if<Pong>(&message)) {
        if (pong->nonce == ping_nonce_) {
            std::lock_guard lock(snapshot_mutex_);
            counters_.last_rtt = std::chrono::nanoseconds(now_ns() - pong->sender_time_ns);
        }
        return;
    } else if (const auto* error = std::get_if<Error>(&message)) {
        begin_close({ProtocolError{error->code, error->text}, true, ""}, std::nullopt);
        return;
    } else if (std::holds_alternative<Bye>(message)) {
        begin_close({std::nullopt, true, "peer said BYE"}, std::nullopt);
        return;
    }
    if (on_message_) on_message_(*this, std::move(message));
}

void Session::send(Message message) {
    asio::post(strand_, [self = shared_from_this(), message = std::move(message)]() mutable {
        if (!self->closing_) self->enqueue(message);
    });
}

void Session::close(std::uint16_t bye_reason) {
    asio::post(strand_, [self = shared_from_this(), bye_reason] {
        self->begin_close({std::nullopt, false, "closed by this side"}, Bye{bye_reason});
    });
}

void Session::fail(ProtocolError error) {
    asio::post(strand_, [self = shared_from_this(), error = std::move(error)] {
        self->begin_close({error, false, ""}, Error{error.code, error.text});
    });
}

void Session::enqueue(const Message& message) {
    std::vector<std::uint8_t> bytes;
    if (auto error = encode_message(message, next_sequence_, bytes)) {
        spdlog::error("{}: cannot encode {}: {}", peer_address_, to_string(type_of(message)), error->text);
        return;
    }
    if (bytes.size() - header_size > state_.peer_max_payload()) {
        // The producer's bug, never the peer's: the link stays up, the message stays here.
        spdlog::error("{}: not sending {} of {} bytes: over the peer's max_payload of {}", peer_address_, to_string(type_of(message)),
                      bytes.size() - header_size, state_.peer_max_payload());
        std::lock_guard lock(snapshot_mutex_);
        ++counters_.refused_oversize;
        return;
    }
    if (auto error = state_.on_send(message)) {
        // Our own bug, never the peer's: refuse loudly rather than corrupt the stream.
        spdlog::error("{}: refusing to send {}: {}", peer_address_, to_string(type_of(message)), error->text);
        begin_close({ProtocolError{ErrorCode::shutting_down, "internal error: " + error->text}, false, ""},
                    Error{ErrorCode::shutting_down, "internal error on the sending side"});
        return;
    }
    const std::size_t queued = queued_bytes_.fetch_add(bytes.size()) + bytes.size();
    write_queue_.push_back({next_sequence_++, std::move(bytes)});
    if (queued > options_.max_queued_bytes && !closing_) {
        begin_close({ProtocolError{ErrorCode::shutting_down, "send queue over its limit: the peer reads too slowly"}, false, ""},
                    Error{ErrorCode::shutting_down, "send queue over its limit"});
        return;
    }
    write_next();
}

void Session::write_next() {
    if (writing_ || write_queue_.empty() || !transport_ready_) return;
    writing_ = true;
    if (options_.write_timeout.count() > 0) {
        write_timer_->expires_after(options_.write_timeout);
        write_timer_->async_wait([self = shared_from_this()](const error_code& ec) {
            if (ec || !self->writing_ || self->closed_) return;
            // Nothing more can be written to a peer that stopped reading, not even an ERROR.
            const auto ms = std::to_string(self->options_.write_timeout.count());
            if (!self->closing_)
                self->begin_close({ProtocolError{ErrorCode::timeout, "the peer stopped reading: one write took over " + ms + " ms"}, false, ""},
                                  std::nullopt);
            self->finish_close();
        });
    }
    with_stream([self = shared_from_this()](auto& stream) {
        asio::async_write(stream, asio::buffer(self->write_queue_.front().bytes),
                          asio::bind_executor(self->strand_, [self](const error_code& ec, std::size_t n) { self->on_written(ec, n); }));
    });
}

void Session::on_written(const error_code& ec, std::size_t n) {
    writing_ = false;
    write_timer_->cancel();
    queued_bytes_.fetch_sub(write_queue_.front().bytes.size());
    write_queue_.pop_front();
    {
        std::lock_guard lock(snapshot_mutex_);
        counters_.bytes_out += n;
        ++counters_.messages_out;
    }
    count_wire_bytes();
    if (ec) {
        if (!closing_) begin_close({std::nullopt, true, "write failed: " + ec.message()}, std::nullopt);
        finish_close();
        return;
    }
    if (!write_queue_.empty()) write_next();
    else if (closing_) finish_close();
    if (on_drained_ && !closed_) on_drained_(queued_bytes_.load());
}

void Session::begin_close(CloseReason reason, std::optional<Message> last_words) {
    if (closing_) return;
    closing_ = true;
    open_ = false;
    const bool quiet = options_.quiet_before_hello && !state_.handshake_done();
    if (reason.error)
        spdlog::log(quiet ? spdlog::level::debug : spdlog::level::warn, "{}: closing: {} ({}){}{}{}", peer_address_, reason.error->text,
                    to_string(reason.error->code), reason.sent_by_peer ? ", said by the peer" : "", reason.detail.empty() ? "" : ": ", reason.detail);
    else
        spdlog::log(quiet ? spdlog::level::debug : spdlog::level::info, "{}: closing{}{}", peer_address_, reason.detail.empty() ? "" : ": ",
                    reason.detail);
    close_reason_ = std::move(reason);
    handshake_timer_->cancel();
    idle_timer_->cancel();
    ping_timer_->cancel();
    if (close_reason_->error) {
        // An error goes out at once: drop what waits behind the write in flight,
        // and give the ERROR the first dropped sequence number, so the peer sees no gap.
        while (write_queue_.size() > (writing_ ? 1u : 0u)) {
            queued_bytes_.fetch_sub(write_queue_.back().bytes.size());
            next_sequence_ = write_queue_.back().sequence;
            write_queue_.pop_back();
        }
    }
    if (last_words && !state_.on_send(*last_words)) {
        std::vector<std::uint8_t> bytes;
        if (!encode_message(*last_words, next_sequence_, bytes)) {
            queued_bytes_.fetch_add(bytes.size());
            write_queue_.push_back({next_sequence_++, std::move(bytes)});
        }
    }
    close_timer_->expires_after(std::chrono::seconds(2));
    close_timer_->async_wait([self = shared_from_this()](const error_code& ec) {
        if (!ec) self->finish_close();
    });
    if (write_queue_.empty())
        finish_close();
    else
        write_next();
}

// Over TLS the reads and writes see plaintext; the bytes on the wire (records, handshake) are the
// kernel's count. Plain TCP's reads and writes are the wire already.
void Session::count_wire_bytes() {
    auto* tls = std::get_if<TlsStream>(&stream_);
    if (!tls) return;
    const auto wire = net::tcp_wire_bytes(tls->lowest_layer().native_handle());
    if (!wire) return;
    std::lock_guard lock(snapshot_mutex_);
    counters_.bytes_in = std::max(counters_.bytes_in, wire->received);
    counters_.bytes_out = std::max(counters_.bytes_out, wire->acked);
}

void Session::finish_close() {
    if (closed_) return;
    closed_ = true;
    count_wire_bytes();  // the last word, while the socket is still there
    close_timer_->cancel();
    write_timer_->cancel();
    with_stream([](auto& stream) {
        error_code ignored;
        auto& socket = stream.lowest_layer();
        socket.shutdown(tcp::socket::shutdown_both, ignored);
        socket.close(ignored);
    });
    auto handler = std::move(on_closed_);
    on_message_ = nullptr;
    on_drained_ = nullptr;
    if (handler) handler(*this, close_reason_ ? *close_reason_ : CloseReason{});
}

void Session::arm_idle_timer() {
    if (options_.idle_timeout.count() <= 0) return;
    idle_timer_->expires_after(options_.idle_timeout);
    idle_timer_->async_wait([self = shared_from_this()](const error_code& ec) {
        if (ec || self->closing_) return;
        const auto ms = std::to_string(self->options_.idle_timeout.count());
        self->begin_close({ProtocolError{ErrorCode::timeout, "nothing heard from the peer for " + ms + " ms"}, false, ""},
                          Error{ErrorCode::timeout, "nothing heard for " + ms + " ms"});
    });
}

void Session::arm_ping_timer() {
    if (options_.ping_interval.count() <= 0) return;
    ping_timer_->expires_after(options_.ping_interval);
    ping_timer_->async_wait([self = shared_from_this()](const error_code& ec) {
        if (ec || self->closing_) return;
        self->enqueue(Ping{++self->ping_nonce_, self->now_ns()});
        self->arm_ping_timer();
    });
}

}  // namespace hrr::protocol
