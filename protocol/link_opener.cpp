#include "protocol/link_opener.hpp"

#include <stdexcept>

namespace hrr::protocol {

LinkOpener::LinkOpener(boost::asio::io_context& io, std::optional<HostPort> listen, std::optional<HostPort> connect,
                       OnSocket on_socket, std::chrono::milliseconds retry_interval)
    : LinkOpener(io, std::move(listen), std::move(connect), std::move(on_socket), [retry_interval] { return retry_interval; }) {}

LinkOpener::LinkOpener(boost::asio::io_context& io, std::optional<HostPort> listen, std::optional<HostPort> connect,
                       OnSocket on_socket, RetryWait retry_wait, FailureHandler failed, TimerService& timers)
    : io_(io),
      listen_(std::move(listen)),
      connect_(std::move(connect)),
      on_socket_(std::move(on_socket)),
      retry_wait_(std::move(retry_wait)),
      failed_(std::move(failed)),
      timers_(timers) {
    if (listen_.has_value() == connect_.has_value()) throw std::invalid_argument("give exactly one of --listen and --connect");
    if (listen_) {
        listener_ = std::make_shared<Listener>(io_, *listen_, guard_.wrap([this](boost::asio::ip::tcp::socket s) { on_socket_(std::move(s), true); }));
        listener_->start();
    } else {
        reconnect();
    }
}

void LinkOpener::reconnect(std::chrono::milliseconds after) {
    if (!connect_) return;
    if (connector_) connector_->stop();
    connector_ = std::make_shared<Connector>(io_, *connect_, retry_wait_,
                                             guard_.wrap([this](boost::asio::ip::tcp::socket s) { on_socket_(std::move(s), false); }), timers_);
    if (failed_) connector_->on_failed_attempt(guard_.wrap([this](const std::string& why) { failed_(why); }));
    connector_->start(after);
}

LinkOpener::~LinkOpener() {
    guard_.revoke();
    stop();
}

void LinkOpener::stop() {
    if (listener_) listener_->stop();
    if (connector_) connector_->stop();
}

std::string LinkOpener::describe() const {
    if (listen_) return "listening on " + listen_->host + ":" + std::to_string(listener_->port());
    return "connecting to " + connect_->host + ":" + std::to_string(connect_->port);
}

}  // namespace hrr::protocol
