#pragma once
// The tracking port (tracking.source dtrack or json): each UDP datagram as it came, with its sender, to `on_datagram` on
// the io thread; what it says is the parsers' business (pose_tracker.hpp).

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <array>
#include <functional>
#include <string_view>

#include "common/concurrency/callback_guard.hpp"
#include "common/config/cluster_config.hpp"

namespace hrr::gateway::tracking {

class TrackingPort {
public:
    // `source`: the sender's IP address, as tracking.allowed_sources names them.
    using OnDatagram = std::function<void(std::string_view datagram, std::string_view source)>;
    // Binds tracking.bind:tracking.port at once (throws where it cannot).
    TrackingPort(boost::asio::io_context& io, const config::TrackingConfig& tracking, OnDatagram on_datagram);
    void close();

private:
    void receive();
    boost::asio::ip::udp::socket socket_;
    boost::asio::ip::udp::endpoint from_;
    std::array<char, 65536> buffer_{};
    OnDatagram on_datagram_;
    CallbackGuard guard_;  // last: revoked first
};

}  // namespace hrr::gateway::tracking
