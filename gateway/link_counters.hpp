#pragma once
// What the link to the remote shows of itself (RemoteLink::counters): /status `link`, /metrics.

#include <cstdint>
#include <optional>
#include <string>

namespace hrr::gateway {

enum class LinkState { connecting, up, down };
const char* to_string(LinkState state);

struct LinkCounters {
    LinkState state = LinkState::connecting;
    std::string peer;
    std::uint64_t bytes_in = 0;   // on the wire, TLS included, every connection since start
    std::uint64_t bytes_out = 0;
    std::optional<double> rtt_ms;
    std::uint64_t connects = 0;   // links established (the server's HELLO arrived)
    std::uint64_t queued_out_bytes = 0;  // written by the gateway, not yet by the socket: the link's send queue
    std::uint64_t failed_attempts = 0;   // connections that ended before the remote's HELLO (TLS refused, cut, silent, garbage)
    std::uint64_t refused = 0;           // listening: connections turned away while the link was up
};

}  // namespace hrr::gateway
