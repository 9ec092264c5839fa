#include "tools/relay/link_relay.hpp"

#include <boost/asio/connect.hpp>
#include <functional>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <spdlog/spdlog.h>

#include <array>

namespace hrr::relay {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

// One direction of a connection: read from `from`, hold in the shaping, write to `to` when due. The
// sender's end of stream goes on after the bytes before it (a half-close: the other direction lives on).
class Pipe {
public:
    Pipe(tcp::socket& from, tcp::socket& to, Shaping shaping, std::uint64_t& counted, asio::io_context& io)
        : from_(from), to_(to), shaping_(shaping), counted_(counted), timer_(io) {}
    template <class Owner>
    void start(std::shared_ptr<Owner> owner) {
        read(owner);
    }
    // A silent cut: nothing read, nothing written, until the connection is closed.
    void pause() {
        paused_ = true;
        timer_.cancel();
    }
    void stop() { timer_.cancel(); }
    bool finished() const { return finished_; }

private:
    template <class Owner>
    void read(std::shared_ptr<Owner> owner) {
        if (reading_ || input_done_ || paused_ || !shaping_.has_room()) return;
        reading_ = true;
        from_.async_read_some(asio::buffer(buffer_.data(), std::min(buffer_.size(), shaping_.room())),
                              [this, owner](const boost::system::error_code& ec, std::size_t n) {
                                  reading_ = false;
                                  if (ec == asio::error::eof) {
                                      input_done_ = true;
                                      return write(owner);  // what came before it first, then the end
                                  }
                                  if (ec) return owner->close();
                                  shaping_.push(std::span(buffer_.data(), n), Clock::now());
                                  write(owner);
                                  read(owner);
                              });
    }
    template <class Owner>
    void write(std::shared_ptr<Owner> owner) {
        if (writing_ || waiting_ || paused_ || finished_) return;
        const auto now = Clock::now();
        const auto due = shaping_.next_due(now);
        if (!due) {
            if (input_done_) {
                finished_ = true;
                boost::system::error_code ignored;
                to_.shutdown(tcp::socket::shutdown_send, ignored);
                owner->direction_finished();
            }
            return;
        }
        if (*due > now) {
            waiting_ = true;
            timer_.expires_at(*due);
            timer_.async_wait([this, owner](const boost::system::error_code& ec) {
                waiting_ = false;
                if (!ec) write(owner);
            });
            return;
        }
        out_ = shaping_.take(now);
        if (out_.empty()) return;
        writing_ = true;
        asio::async_write(to_, asio::buffer(out_), [this, owner](const boost::system::error_code& ec, std::size_t n) {
            writing_ = false;
            if (ec) return owner->close();
            counted_ += n;
            write(owner);
            read(owner);  // room again
        });
    }

    tcp::socket& from_;
    tcp::socket& to_;
    ShapedDirection shaping_;
    std::uint64_t& counted_;
    asio::steady_timer timer_;
    std::array<std::uint8_t, 64 * 1024> buffer_{};
    std::vector<std::uint8_t> out_;
    bool reading_ = false, writing_ = false, waiting_ = false;
    bool input_done_ = false, finished_ = false, paused_ = false;
};

class RelayConnection : public std::enable_shared_from_this<RelayConnection> {
public:
    // Owns what its handlers touch: the target, the counters it adds to, and `closed` (the relay's, guarded:
    // the relay may be gone before a handler of this connection runs).
    using Closed = std::function<void(const std::shared_ptr<RelayConnection>&)>;
    RelayConnection(asio::io_context& io, tcp::socket client, HostPort target, Shaping forward, Shaping back,
                    std::shared_ptr<RelayCounters> counters, Closed closed)
        : target_(std::move(target)),
          counters_(std::move(counters)),
          closed_handler_(std::move(closed)),
          client_(std::move(client)),
          server_(io),
          resolver_(io),
          forward_(client_, server_, forward, counters_->bytes_forward, io),
          back_(server_, client_, back, counters_->bytes_back, io) {}

    void start() {
        auto self = shared_from_this();
        resolver_.async_resolve(target_.host, std::to_string(target_.port),
                                [this, self](const boost::system::error_code& ec, tcp::resolver::results_type found) {
                                    if (closed_) return;  // cut while resolving
                                    if (ec) return close();
                                    asio::async_connect(server_, found, [this, self](const boost::system::error_code& ec, const tcp::endpoint&) {
                                        if (closed_) return;  // cut while connecting
                                        if (ec) {
                                            spdlog::warn("relay: cannot reach {}:{}: {}", target_.host, target_.port, ec.message());
                                            return close();
                                        }
                                        boost::system::error_code ignored;
                                        server_.set_option(tcp::no_delay(true), ignored);
                                        forward_.start(self);
                                        back_.start(self);
                                    });
                                });
    }
    void pause() {
        forward_.pause();
        back_.pause();
    }
    // Both directions ended as their senders ended them: the connection is done.
    void direction_finished() {
        if (forward_.finished() && back_.finished()) close();
    }
    void close() {
        if (closed_) return;
        closed_ = true;
        resolver_.cancel();
        boost::system::error_code ignored;
        client_.close(ignored);
        server_.close(ignored);
        forward_.stop();
        back_.stop();
        closed_handler_(shared_from_this());
    }

private:
    HostPort target_;
    std::shared_ptr<RelayCounters> counters_;
    Closed closed_handler_;
    tcp::socket client_, server_;
    tcp::resolver resolver_;
    Pipe forward_, back_;
    bool closed_ = false;
};

LinkRelay::LinkRelay(asio::io_context& io, const HostPort& listen, HostPort target, Shaping forward, Shaping back)
    : io_(io), acceptor_(io), target_(std::move(target)), forward_(forward), back_(back), counters_(std::make_shared<RelayCounters>()) {
    tcp::resolver resolver(io);
    const tcp::endpoint endpoint = *resolver.resolve(listen.host, std::to_string(listen.port), tcp::resolver::passive).begin();
    acceptor_.open(endpoint.protocol());
    acceptor_.set_option(tcp::acceptor::reuse_address(true));
    acceptor_.bind(endpoint);
    acceptor_.listen();
}

std::uint16_t LinkRelay::port() const { return acceptor_.local_endpoint().port(); }

void LinkRelay::start() { accept(); }

bool LinkRelay::is_cut() const { return Clock::now() < cut_until_; }

void LinkRelay::accept() {
    acceptor_.async_accept(guard_.wrap([this](const boost::system::error_code& ec, tcp::socket socket) {
        if (stopped_ || ec == asio::error::operation_aborted) return;
        if (!ec) {
            if (is_cut()) {
                ++counters_->refused_while_cut;
                boost::system::error_code ignored;
                socket.close(ignored);
            } else {
                ++counters_->connections;
                boost::system::error_code ignored;
                socket.set_option(tcp::no_delay(true), ignored);
                auto c = std::make_shared<RelayConnection>(io_, std::move(socket), target_, forward_, back_, counters_,
                                                           guard_.wrap([this](const std::shared_ptr<RelayConnection>& closed) {
                                                               connections_.erase(closed);
                                                           }));
                connections_.insert(c);
                c->start();
            }
        }
        accept();
    }));
}

LinkRelay::~LinkRelay() {
    guard_.revoke();
    stop();
}

void LinkRelay::cut(std::chrono::milliseconds how_long, CutKind kind) {
    cut_until_ = Clock::now() + how_long;
    const auto open = connections_;  // close() erases from the set
    if (kind == CutKind::close) {
        for (const auto& c : open) c->close();
        spdlog::info("relay: link cut for {} ms ({} connection(s) closed)", how_long.count(), open.size());
        return;
    }
    // Silence: the connections stay open and carry nothing, as over a dead route; when the cut ends they
    // are closed (their TCP would long have given up) and new ones are carried again.
    for (const auto& c : open) c->pause();
    auto timer = std::make_shared<asio::steady_timer>(io_, how_long);
    timer->async_wait([timer, open](const boost::system::error_code& ec) {  // owns what it closes
        if (ec) return;
        for (const auto& c : open) c->close();
    });
    spdlog::info("relay: link silent for {} ms ({} connection(s) held)", how_long.count(), open.size());
}

void LinkRelay::stop() {
    stopped_ = true;
    boost::system::error_code ignored;
    acceptor_.close(ignored);
    const auto open = connections_;
    for (const auto& c : open) c->close();
}

}  // namespace hrr::relay
