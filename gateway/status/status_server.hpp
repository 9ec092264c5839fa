#pragma once
// The status endpoint (CONFIG.md §5, status.listen) over Boost.Beast, shaped
// like Beast's own servers: a listener that accepts, one small session per
// connection with a timeout on every read and write, requests bounded in
// header and body size (a malformed one gets 400, an oversized one 413), at
// most 64 connections at once. It never touches the link: the handler only
// reads figures the gateway publishes.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/net/host_port.hpp"

namespace hrr::gateway {

struct HttpRequest {
    std::string method, target, body;
    std::string authorization, cookie, content_type;  // the headers, empty when absent
    std::optional<std::string> host;                  // the Host header; nullopt when absent
    std::string peer;                                 // the client's address, as the socket has it
};

struct HttpReply {
    unsigned status = 200;
    std::string content_type = "application/json";
    std::string body;
    std::vector<std::pair<std::string, std::string>> headers;  // more fields (Set-Cookie, Location, …)
};

class StatusServer {
public:
    // `handle` answers a well-formed request (on the io thread).
    using Handler = std::function<HttpReply(const HttpRequest& request)>;
    StatusServer(boost::asio::io_context& io, const HostPort& where, Handler handle);
    ~StatusServer();
    void start();
    void stop();
    std::uint16_t port() const;

    struct State;  // shared with the connections, which may outlive the server by a moment

private:
    std::shared_ptr<State> state_;
};

}  // namespace hrr::gateway
