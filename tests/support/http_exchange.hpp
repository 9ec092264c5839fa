#pragma once
// One HTTP exchange over loopback, raw bytes out, the whole reply back: the
// server closes after a reply without keep-alive. For tests of endpoints.
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <cstdint>
#include <string>

namespace hrr::test {

inline std::string http_exchange(std::uint16_t port, const std::string& request) {
    boost::asio::io_context client;
    boost::asio::ip::tcp::socket s(client);
    s.connect({boost::asio::ip::make_address("127.0.0.1"), port});
    boost::asio::write(s, boost::asio::buffer(request));
    std::string reply;
    boost::system::error_code ec;
    boost::asio::read(s, boost::asio::dynamic_buffer(reply), ec);
    return reply;
}

// The body of GET `target` (empty when the reply has none).
inline std::string http_get_body(std::uint16_t port, const std::string& target) {
    const std::string reply = http_exchange(port, "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    const auto body = reply.find("\r\n\r\n");
    return body == std::string::npos ? std::string() : reply.substr(body + 4);
}

}  // namespace hrr::test
