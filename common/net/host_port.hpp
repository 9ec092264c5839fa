#pragma once
// "HOST:PORT" and "[v6]:PORT", as command lines and the cluster config write
// an endpoint. Parsing only: no resolving, no sockets.

#include <cstdint>
#include <string>

namespace hrr {

struct HostPort {
    std::string host;
    std::uint16_t port = 0;
};

// Throws std::invalid_argument with the reason.
HostPort parse_host_port(const std::string& text);

}  // namespace hrr
