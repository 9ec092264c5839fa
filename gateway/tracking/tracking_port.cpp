#include "gateway/tracking/tracking_port.hpp"

namespace hrr::gateway::tracking {

namespace asio = boost::asio;

TrackingPort::TrackingPort(asio::io_context& io, const config::TrackingConfig& t, OnDatagram on_datagram)
    : socket_(io, asio::ip::udp::endpoint(asio::ip::make_address(t.bind), std::uint16_t(t.port))), on_datagram_(std::move(on_datagram)) {
    receive();
}

void TrackingPort::close() {
    boost::system::error_code ignored;
    socket_.close(ignored);
}

void TrackingPort::receive() {
    socket_.async_receive_from(asio::buffer(buffer_), from_, guard_.wrap([this](const boost::system::error_code& ec, std::size_t n) {
        if (ec == asio::error::operation_aborted) return;
        if (!ec) on_datagram_(std::string_view(buffer_.data(), n), from_.address().to_string());
        receive();
    }));
}

}  // namespace hrr::gateway::tracking
