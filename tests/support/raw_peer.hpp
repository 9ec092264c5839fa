#pragma once
// A blocking loopback socket that speaks HRR/1 by hand, for tests of peers
// that misbehave or follow a script: it writes bytes made with the wire codec
// and reads with a StreamDecoder of its own, so nothing of our Session helps
// it. Every read returns within 200 ms, so each wait is bounded.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <functional>
#include <optional>
#include <thread>
#include <vector>

#include "protocol/message_codec.hpp"
#include "protocol/stream_decoder.hpp"

namespace hrr::test {

using namespace hrr::protocol;
namespace asio = boost::asio;
using namespace std::chrono_literals;

class RawPeer {
public:
    using Clock = std::chrono::steady_clock;
    // A receive buffer set here, before the connection exists, bounds what the kernel holds for us.
    RawPeer(asio::io_context& io, std::uint16_t port, int receive_buffer = 0) : socket_(io) {
        socket_.open(asio::ip::tcp::v4());
        if (receive_buffer > 0) socket_.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
        socket_.connect({asio::ip::make_address("127.0.0.1"), port});
        bound_reads();
    }
    // The server's end of a connection it accepted (a scripted render server).
    explicit RawPeer(asio::ip::tcp::socket accepted) : socket_(std::move(accepted)) { bound_reads(); }
    void send(const Message& m) {
        std::vector<std::uint8_t> bytes;
        const auto error = encode_message(m, sequence_, bytes);
        ASSERT_FALSE(error) << error->text;
        ++sequence_;
        send_bytes(bytes);
    }
    void send_bytes(const std::vector<std::uint8_t>& bytes) {
        asio::write(socket_, asio::buffer(bytes));
        bytes_written_ += bytes.size();
    }
    void hello(std::uint32_t max_payload = default_max_payload, Role role = Role::client) {
        send(Hello{role, 1, 1, all_codecs_mask, max_payload, "raw-peer"});
    }
    // Reads until `done` says so, the peer closes, or `limit` passes. With a
    // rate, it reads no faster than that many bytes a second.
    void read_until(const std::function<bool(const Message&)>& done, std::chrono::milliseconds limit, double bytes_per_second = 0) {
        const auto start = Clock::now();
        std::size_t read_here = 0;
        std::vector<std::uint8_t> buffer(bytes_per_second > 0 ? 16384 : 65536);
        while (!closed_ && Clock::now() - start < limit) {
            boost::system::error_code ec;
            const std::size_t got = socket_.read_some(asio::buffer(buffer), ec);
            if (ec == asio::error::would_block || ec == asio::error::try_again || ec == asio::error::timed_out) continue;
            if (ec) {
                closed_ = true;
                break;
            }
            bytes_read_ += got;
            read_here += got;
            std::span<const std::uint8_t> in(buffer.data(), got);
            bool finished = false;  // the rest of this chunk is still decoded: the stream must stay in step
            while (!in.empty()) {
                auto step = decoder_.decode(in);
                if (auto* bad = std::get_if<ProtocolError>(&step)) {
                    ADD_FAILURE() << "the server's bytes do not decode: " << bad->text;
                    closed_ = true;
                    return;
                }
                if (auto* m = std::get_if<Message>(&step)) {
                    record(*m);
                    finished = finished || done(*m);
                }
            }
            if (finished) return;
            if (bytes_per_second > 0)  // this reader's own pace, not a wait for the server
                std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(read_here / bytes_per_second)));
        }
    }
    std::optional<Error> read_error(std::chrono::milliseconds limit = 10s) {
        read_until([](const Message& m) { return std::holds_alternative<Error>(m); }, limit);
        return error_;
    }
    // What arrived before the server hung up, without decoding it (TLS
    // records, perhaps); nullopt when it did not hang up within `limit`.
    std::optional<std::vector<std::uint8_t>> bytes_until_closed(std::chrono::milliseconds limit) {
        std::vector<std::uint8_t> all, buffer(4096);
        const auto start = Clock::now();
        while (Clock::now() - start < limit) {
            boost::system::error_code ec;
            const std::size_t got = socket_.read_some(asio::buffer(buffer), ec);
            if (ec == asio::error::would_block || ec == asio::error::try_again || ec == asio::error::timed_out) continue;
            if (ec) return all;
            all.insert(all.end(), buffer.begin(), buffer.begin() + std::ptrdiff_t(got));
        }
        return std::nullopt;
    }

    // Ends the connection the way a careful peer does: no more bytes from us (FIN), then reading until
    // the other side closes too, so nothing we sent is lost to a reset (a close with unread bytes sends RST).
    bool close_gracefully(std::chrono::milliseconds limit = 5s) {
        boost::system::error_code ignored;
        socket_.shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
        const bool closed = bytes_until_closed(limit).has_value();
        socket_.close(ignored);
        return closed;
    }

    std::optional<Error> error_;
    std::vector<Tile> tiles;
    std::vector<FrameBegin> begins;
    std::vector<FrameEnd> ends;
    std::vector<Message> others;  // every message but tiles, frame begins and ends, in order
    std::size_t bytes_read_ = 0;
    std::size_t bytes_written_ = 0;
    bool closed_ = false;
    asio::ip::tcp::socket& socket() { return socket_; }

private:
    void record(const Message& m) {
        if (auto* e = std::get_if<Error>(&m)) error_ = *e;
        if (auto* b = std::get_if<FrameBegin>(&m)) begins.push_back(*b);
        if (auto* t = std::get_if<Tile>(&m)) tiles.push_back(*t);
        if (auto* e = std::get_if<FrameEnd>(&m)) ends.push_back(*e);
        if (!std::holds_alternative<Tile>(m) && !std::holds_alternative<FrameBegin>(m) && !std::holds_alternative<FrameEnd>(m)) others.push_back(m);
    }
    void bound_reads() {
        timeval tv{0, 200 * 1000};  // reads return every 200 ms, so every wait is bounded
        ::setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    }
    asio::ip::tcp::socket socket_;
    StreamDecoder decoder_;
    std::uint32_t sequence_ = 0;
};

}  // namespace hrr::test
