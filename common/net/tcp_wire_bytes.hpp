#pragma once
// What a TCP connection carried on the wire, as the kernel counts it (TCP_INFO):
// for a TLS link, the records, where the application only sees plaintext.
// CONFIG.md §5 counts a link's bytes on the wire, TLS included.

#include <cstdint>
#include <optional>

namespace hrr::net {

struct WireBytes {
    std::uint64_t received = 0;  // payload bytes received
    std::uint64_t acked = 0;     // payload bytes sent and acknowledged by the peer
};

// nullopt when the descriptor is no TCP socket or the kernel does not say (before Linux 4.1).
std::optional<WireBytes> tcp_wire_bytes(int fd);

}  // namespace hrr::net
