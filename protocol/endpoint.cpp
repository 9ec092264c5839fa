#include "protocol/endpoint.hpp"

#include <boost/asio/connect.hpp>
#include <spdlog/spdlog.h>
#include <stdexcept>

namespace hrr::protocol {

namespace asio = boost::asio;
using boost::system::error_code;

Listener::Listener(asio::io_context& io, const HostPort& where, AcceptHandler on_accept)
    : io_(io), acceptor_(io), on_accept_(std::move(on_accept)), retry_timer_(io) {
    tcp::resolver resolver(io);
    const auto results = resolver.resolve(where.host, std::to_string(where.port), tcp::resolver::passive);
    const tcp::endpoint endpoint = *results.begin();
    acceptor_.open(endpoint.protocol());
    acceptor_.set_option(tcp::acceptor::reuse_address(true));
    acceptor_.bind(endpoint);
    acceptor_.listen();
    port_ = acceptor_.local_endpoint().port();
}

void Listener::start() { accept_next(); }

void Listener::stop() {
    error_code ignored;
    acceptor_.close(ignored);
    retry_timer_.cancel();
}

void Listener::accept_next() {
    acceptor_.async_accept(io_, [self = shared_from_this()](const error_code& ec, tcp::socket socket) {
        if (ec == asio::error::operation_aborted || !self->acceptor_.is_open()) return;
        if (ec) return self->back_off(ec);
        if (self->backoff_.count() > 0) spdlog::info("accepting connections on port {} again", self->port_);
        self->backoff_ = std::chrono::milliseconds(0);
        error_code ignored;
        socket.set_option(tcp::no_delay(true), ignored);
        self->on_accept_(std::move(socket));
        self->accept_next();
    });
}

void Listener::back_off(const error_code& ec) {
    // The pending connection stays in the kernel's backlog; accepting it again at once would spin a core.
    if (backoff_.count() == 0) spdlog::warn("cannot accept on port {}: {}; retrying with backoff", port_, ec.message());
    backoff_ = std::min(std::chrono::milliseconds(2000), std::max(std::chrono::milliseconds(50), backoff_ * 2));
    retry_timer_.expires_after(backoff_);
    retry_timer_.async_wait([self = shared_from_this()](const error_code& e) {
        if (!e && self->acceptor_.is_open()) self->accept_next();
    });
}

Connector::Connector(asio::io_context& io, HostPort where, std::chrono::milliseconds retry_interval,
                     std::chrono::milliseconds give_up_after, ConnectHandler on_connect, GiveUpHandler on_give_up)
    : io_(io),
      where_(std::move(where)),
      retry_wait_([retry_interval] { return retry_interval; }),
      give_up_after_(give_up_after),
      on_connect_(std::move(on_connect)),
      on_give_up_(std::move(on_give_up)),
      resolver_(io),
      timer_(TimerService::steady().make_timer(io.get_executor())) {}

Connector::Connector(asio::io_context& io, HostPort where, RetryWait retry_wait, ConnectHandler on_connect, TimerService& timers)
    : io_(io),
      where_(std::move(where)),
      retry_wait_(std::move(retry_wait)),
      give_up_after_(0),
      on_connect_(std::move(on_connect)),
      resolver_(io),
      timer_(timers.make_timer(io.get_executor())) {}

void Connector::start(std::chrono::milliseconds first_wait) {
    started_ = std::chrono::steady_clock::now();
    if (first_wait.count() <= 0) return attempt();
    timer_->expires_after(first_wait);
    timer_->async_wait([self = shared_from_this()](const error_code& ec) {
        if (!ec) self->attempt();
    });
}

void Connector::stop() {
    stopped_ = true;
    timer_->cancel();
    resolver_.cancel();
    if (socket_) {
        error_code ignored;
        socket_->close(ignored);
    }
}

void Connector::attempt() {
    if (stopped_) return;
    ++attempts_;
    resolver_.async_resolve(where_.host, std::to_string(where_.port),
                            [self = shared_from_this()](const error_code& ec, tcp::resolver::results_type results) {
                                if (self->stopped_) return;
                                if (ec) return self->retry_later("cannot resolve " + self->where_.host + ": " + ec.message());
                                self->socket_ = std::make_unique<tcp::socket>(self->io_);
                                asio::async_connect(*self->socket_, results, [self](const error_code& ec2, const tcp::endpoint&) {
                                    if (self->stopped_) return;
                                    if (ec2) return self->retry_later(ec2.message());
                                    self->socket_->set_option(tcp::no_delay(true));
                                    auto socket = std::move(*self->socket_);
                                    self->socket_.reset();
                                    self->on_connect_(std::move(socket));
                                });
                            });
}

void Connector::retry_later(const std::string& why) {
    if (on_failure_) on_failure_(why);
    const std::chrono::milliseconds wait = retry_wait_();
    if (give_up_after_.count() > 0 && std::chrono::steady_clock::now() - started_ + wait > give_up_after_) {
        if (on_give_up_) on_give_up_("gave up connecting to " + where_.host + ":" + std::to_string(where_.port) + " after " +
                                     std::to_string(attempts_) + " attempts: " + why);
        return;
    }
    timer_->expires_after(wait);
    timer_->async_wait([self = shared_from_this()](const error_code& ec) {
        if (!ec) self->attempt();
    });
}

}  // namespace hrr::protocol
