#include "gateway/status/http_request.hpp"

#include <string>

namespace hrr::gateway {

namespace http = boost::beast::http;

void limit_request(HttpRequestParser& parser) {
    parser.header_limit(max_request_header_bytes);
    parser.body_limit(max_request_body_bytes);
}

HttpReply refusal(const boost::beast::error_code& ec) {
    if (ec == http::error::body_limit || ec == http::error::header_limit) return {413, "text/plain", "request too large\n", {}};
    return {400, "text/plain", "malformed request: " + ec.message() + "\n", {}};
}

HttpRequest http_request_of(http::request<http::string_body>& request, std::string peer) {
    HttpRequest r;
    r.method = std::string(request.method_string());
    r.target = std::string(request.target());
    r.body = std::move(request.body());
    r.authorization = std::string(request[http::field::authorization]);
    r.cookie = std::string(request[http::field::cookie]);
    r.content_type = std::string(request[http::field::content_type]);
    if (const auto host = request.find(http::field::host); host != request.end()) r.host = std::string(host->value());
    r.peer = std::move(peer);
    return r;
}

}  // namespace hrr::gateway
