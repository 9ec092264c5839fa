#include "common/net/host_port.hpp"

#include <charconv>
#include <stdexcept>

namespace hrr {

HostPort parse_host_port(const std::string& text) {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
        throw std::invalid_argument("'" + text + "' is not HOST:PORT");
    HostPort hp;
    hp.host = text.substr(0, colon);
    if (hp.host.size() >= 2 && hp.host.front() == '[' && hp.host.back() == ']') hp.host = hp.host.substr(1, hp.host.size() - 2);
    const std::string port = text.substr(colon + 1);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value > 65535)
        throw std::invalid_argument("'" + port + "' in '" + text + "' is not a port number 0..65535");
    hp.port = static_cast<std::uint16_t>(value);
    return hp;
}

}  // namespace hrr
