#pragma once
// A userspace TCP relay that stands for a link between two sites (bench/e2e, fault tests): every
// connection accepted on one side is carried to the other, each direction through a ShapedDirection
// (one-way delay, byte rate, bounded buffer); an end of stream is passed on after the bytes before it.
// cut() drops the link for a while (CutKind): new connections are closed as they come until the time
// is up. One io thread; no strand needed.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <set>

#include "common/concurrency/callback_guard.hpp"
#include "common/net/host_port.hpp"
#include "tools/relay/link_shaping.hpp"

namespace hrr::relay {

struct RelayCounters {
    std::uint64_t connections = 0, refused_while_cut = 0;
    std::uint64_t bytes_forward = 0, bytes_back = 0;  // listen side → connect side, and back
};

class RelayConnection;

// How a cut looks to the ends: `close` ends every connection at once (a reset route, a rebooted
// firewall); `silent` keeps them open and carries nothing (a dead route: only timeouts notice).
enum class CutKind { close, silent };

class LinkRelay {
public:
    LinkRelay(boost::asio::io_context& io, const HostPort& listen, HostPort target, Shaping forward, Shaping back);
    ~LinkRelay();
    void start();
    void stop();
    void cut(std::chrono::milliseconds how_long, CutKind kind = CutKind::close);
    std::uint16_t port() const;
    const RelayCounters& counters() const { return *counters_; }

private:
    void accept();
    bool is_cut() const;

    boost::asio::io_context& io_;
    boost::asio::ip::tcp::acceptor acceptor_;
    HostPort target_;
    Shaping forward_, back_;
    std::set<std::shared_ptr<RelayConnection>> connections_;
    Clock::time_point cut_until_{};
    std::shared_ptr<RelayCounters> counters_;  // shared with the connections, which may outlive this
    bool stopped_ = false;
    CallbackGuard guard_;
};

}  // namespace hrr::relay
