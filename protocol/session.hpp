#pragma once
// One HRR/1 connection over Asio, plain TCP or TLS: bytes in and out, the
// HELLO exchange, heartbeats and timeouts, a bounded send queue. It owns no
// protocol rules of its own: StreamDecoder turns bytes into messages and
// SessionState judges them, so both are tested without sockets.
//
// Threading: every member runs on the session's strand. send(), close(),
// fail() and the snapshots may be called from any thread; handlers are called
// on the strand. On TLS nothing is written before the handshake completes
// (Asio allows one composed operation of each kind on an ssl::stream).

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/stream.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <variant>

#include "protocol/session_state.hpp"
#include "protocol/timer_service.hpp"
#include "protocol/stream_decoder.hpp"

namespace hrr::protocol {

struct SessionOptions {
    Hello hello;  // what this side announces; hello.role is this side's role
    std::chrono::milliseconds handshake_timeout{10000};
    std::chrono::milliseconds idle_timeout{15000};  // no byte from the peer for this long: ERROR 10
    std::chrono::milliseconds ping_interval{2000};  // 0: no heartbeats
    std::chrono::milliseconds write_timeout{20000}; // one message not written for this long: the peer stopped reading
    std::size_t max_queued_bytes = 256u << 20;      // send() past this closes with ERROR 11
    // TLS, the side that connected: the name the peer's certificate must carry (and SNI); empty: not checked.
    std::string tls_server_name;
    // The owner logs connections that end before the peer's HELLO itself (a listener's storms): the session
    // then says so at debug level only.
    bool quiet_before_hello = false;
    // The clock and timers every timeout and heartbeat runs on (nullptr: the steady clock's); it must
    // outlive the session.
    TimerService* timers = nullptr;
};

struct SessionCounters {
    std::uint64_t bytes_in = 0;   // on the wire: over TLS the records and the handshake too (the kernel's count)
    std::uint64_t bytes_out = 0;  // on the wire; over TLS what the peer acknowledged
    std::uint64_t messages_in = 0;
    std::uint64_t messages_out = 0;
    std::uint64_t unknown_skipped = 0;
    std::uint64_t refused_oversize = 0;  // messages over the peer's max_payload that we did not send (our bug)
    std::optional<std::chrono::nanoseconds> last_rtt;
};

// How a connection ended: nullopt error is an orderly close (BYE, or the peer
// closed after the handshake); `sent_by_peer` tells whose error it was.
struct CloseReason {
    std::optional<ProtocolError> error;
    bool sent_by_peer = false;
    std::string detail;  // transport errors and context, for the log
};

class Session : public std::enable_shared_from_this<Session> {
public:
    using tcp = boost::asio::ip::tcp;
    using TlsStream = boost::asio::ssl::stream<tcp::socket>;
    using MessageHandler = std::function<void(Session&, Message&&)>;
    using CloseHandler = std::function<void(Session&, const CloseReason&)>;
    using DrainHandler = std::function<void(std::size_t queued_bytes)>;

    // `accepted` says which side of the TCP (and TLS) handshake we are: TLS
    // roles follow who connected, HRR/1 roles follow HELLO.
    static std::shared_ptr<Session> create(tcp::socket socket, std::shared_ptr<boost::asio::ssl::context> tls,
                                           bool accepted, SessionOptions options);

    void on_message(MessageHandler handler) { on_message_ = std::move(handler); }
    void on_closed(CloseHandler handler) { on_closed_ = std::move(handler); }
    // After each message written, with what still waits: producers that
    // watch queued_bytes() wait for this rather than poll.
    void on_drained(DrainHandler handler) { on_drained_ = std::move(handler); }
    // Set the handlers before start(); they run on the session's strand.

    // Handshakes TLS if configured, sends HELLO and starts reading.
    void start();
    void send(Message message);
    // Orderly: BYE (reason), then close once the queue has drained.
    void close(std::uint16_t bye_reason = 0);
    // With an error: ERROR (code, text), then close.
    void fail(ProtocolError error);
    // Instead of start(), for a connection this side will not serve: ERROR
    // (before any HELLO) and close; on TLS it closes without a handshake.
    void refuse(ProtocolError error);
    // Closes at once, saying nothing: for a connection still in its handshake that must make room (a
    // listener's storm of connections that never say HELLO). Its close handler gets `error`.
    void drop(ProtocolError error);

    std::size_t queued_bytes() const { return queued_bytes_.load(std::memory_order_relaxed); }
    bool is_open() const { return open_.load(); }
    // Snapshot, safe from any thread.
    SessionCounters counters() const;
    std::optional<Hello> peer_hello() const;
    std::string peer_address() const { return peer_address_; }

    ~Session();

private:
    Session(tcp::socket socket, std::shared_ptr<boost::asio::ssl::context> tls, bool accepted, SessionOptions options);

    template <class F>
    void with_stream(F&& f);
    void begin_protocol();
    void read_more();
    void on_read(const boost::system::error_code& ec, std::size_t n);
    void handle_message(Message&& message);
    void enqueue(const Message& message);
    void write_next();
    void on_written(const boost::system::error_code& ec, std::size_t n);
    void begin_close(CloseReason reason, std::optional<Message> last_words);
    void finish_close();
    void count_wire_bytes();
    void arm_idle_timer();
    void arm_ping_timer();
    std::uint64_t now_ns() const;

    boost::asio::strand<boost::asio::any_io_executor> strand_;
    std::string peer_address_;
    std::variant<tcp::socket, TlsStream> stream_;
    bool accepted_;
    SessionOptions options_;
    StreamDecoder decoder_;
    SessionState state_;

    std::array<std::uint8_t, 64 * 1024> read_buffer_{};
    struct Queued {
        std::uint32_t sequence;
        std::vector<std::uint8_t> bytes;
    };
    std::deque<Queued> write_queue_;
    bool writing_ = false;
    bool transport_ready_;  // TCP: at once; TLS: once the handshake is done (no write may start before)
    std::uint32_t next_sequence_ = 0;
    std::atomic<std::size_t> queued_bytes_{0};
    std::atomic<bool> open_{true};
    bool closing_ = false;
    bool closed_ = false;
    std::optional<CloseReason> close_reason_;

    TimerService& timers_;
    std::unique_ptr<LinkTimer> handshake_timer_;
    std::unique_ptr<LinkTimer> idle_timer_;
    std::unique_ptr<LinkTimer> ping_timer_;
    std::unique_ptr<LinkTimer> close_timer_;
    std::unique_ptr<LinkTimer> write_timer_;
    std::uint64_t ping_nonce_ = 0;

    mutable std::mutex snapshot_mutex_;  // guards the two fields below for other threads
    SessionCounters counters_;
    std::optional<Hello> peer_hello_snapshot_;

    MessageHandler on_message_;
    CloseHandler on_closed_;
    DrainHandler on_drained_;
};

}  // namespace hrr::protocol
