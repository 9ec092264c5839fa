// Only <linux/tcp.h> has the byte counters of struct tcp_info; it clashes with <netinet/tcp.h>,
// so it is included here alone.
#include "common/net/tcp_wire_bytes.hpp"

#include <linux/tcp.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstddef>

namespace hrr::net {

std::optional<WireBytes> tcp_wire_bytes(int fd) {
    tcp_info info{};
    socklen_t size = sizeof info;
    if (getsockopt(fd, IPPROTO_TCP, TCP_INFO, &info, &size) != 0) return std::nullopt;
    if (size < offsetof(tcp_info, tcpi_bytes_received) + sizeof info.tcpi_bytes_received) return std::nullopt;
    return WireBytes{info.tcpi_bytes_received, info.tcpi_bytes_acked};
}

}  // namespace hrr::net
