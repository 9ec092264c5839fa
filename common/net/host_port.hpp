#pragma once
// "HOST:PORT" and "[v6]:PORT", as command lines and the cluster config write
// an endpoint. Parsing only: no resolving, no sockets.

#include <cstdint>
#include <string>
#include <string_view>

namespace hrr {

struct HostPort {
    std::string host;
    std::uint16_t port = 0;
};

// Throws std::invalid_argument with the reason.
HostPort parse_host_port(const std::string& text);

// An IPv4 or IPv6 address written as such (no brackets), not a name.
bool is_ip_literal(std::string_view host);
// CONFIG.md §3a's loopback: 127.0.0.0/8, ::1 and the name localhost (in any case). Every other
// address or name, 0.0.0.0 and :: included, reaches beyond this machine.
bool is_loopback_host(std::string_view host);
// Two IP literals for the same address, however written ("::1" and "0::1"; "10.0.0.7" and the
// IPv4-mapped "::ffff:10.0.0.7" a dual-stack socket reports). False when either is no address.
bool same_ip_address(std::string_view a, std::string_view b);

}  // namespace hrr
