#include "common/net/host_port.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstring>
#include <optional>
#include <stdexcept>

namespace hrr {

HostPort parse_host_port(const std::string& text) {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
        throw std::invalid_argument("'" + text + "' is not HOST:PORT");
    HostPort hp;
    hp.host = text.substr(0, colon);
    if (hp.host.size() >= 2 && hp.host.front() == '[' && hp.host.back() == ']') hp.host = hp.host.substr(1, hp.host.size() - 2);
    // An empty host binds every address ("[]:9100"): never what a config means by a host.
    if (hp.host.empty()) throw std::invalid_argument("'" + text + "' names no host");
    const std::string port = text.substr(colon + 1);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value > 65535)
        throw std::invalid_argument("'" + port + "' in '" + text + "' is not a port number 0..65535");
    hp.port = static_cast<std::uint16_t>(value);
    return hp;
}

namespace {
// inet_pton needs a terminated string; a host longer than any address is none.
bool parse_address(std::string_view host, int family, void* out) {
    std::array<char, 64> text{};
    if (host.empty() || host.size() >= text.size()) return false;
    std::copy(host.begin(), host.end(), text.begin());
    return inet_pton(family, text.data(), out) == 1;
}
}  // namespace

bool is_ip_literal(std::string_view host) {
    in_addr v4{};
    in6_addr v6{};
    return parse_address(host, AF_INET, &v4) || parse_address(host, AF_INET6, &v6);
}

namespace {
// The address as 16 bytes of IPv6, IPv4 mapped; nullopt when it is not an IP literal.
std::optional<std::array<unsigned char, 16>> as_ipv6(std::string_view host) {
    std::array<unsigned char, 16> bytes{};
    in_addr v4{};
    if (parse_address(host, AF_INET, &v4)) {
        bytes[10] = bytes[11] = 0xff;
        std::memcpy(bytes.data() + 12, &v4, 4);
        return bytes;
    }
    in6_addr v6{};
    if (!parse_address(host, AF_INET6, &v6)) return std::nullopt;
    std::memcpy(bytes.data(), &v6, 16);
    return bytes;
}
}  // namespace

bool same_ip_address(std::string_view a, std::string_view b) {
    const auto x = as_ipv6(a), y = as_ipv6(b);
    return x && y && *x == *y;
}

bool is_loopback_host(std::string_view host) {
    constexpr std::string_view localhost = "localhost";
    if (host.size() == localhost.size() &&
        std::equal(host.begin(), host.end(), localhost.begin(), [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; }))
        return true;
    in_addr v4{};
    if (parse_address(host, AF_INET, &v4)) return (ntohl(v4.s_addr) >> 24) == 127;
    in6_addr v6{};
    return parse_address(host, AF_INET6, &v6) && std::memcmp(&v6, &in6addr_loopback, sizeof v6) == 0;
}

}  // namespace hrr
