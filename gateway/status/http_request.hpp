#pragma once
// How the status endpoint reads one HTTP request, apart from any socket: Beast's parser with the
// endpoint's limits, and the parsed request as StatusRoutes takes it. StatusServer reads through it,
// and so does the fuzzer (tests/fuzz/fuzz_http_request.cpp), which feeds it bytes.

#include <boost/beast/http.hpp>

#include <cstdint>
#include <optional>

#include "gateway/status/status_server.hpp"

namespace hrr::gateway {

using HttpRequestParser = boost::beast::http::request_parser<boost::beast::http::string_body>;

constexpr std::size_t max_request_header_bytes = 8192;
constexpr std::uint64_t max_request_body_bytes = 64 * 1024;

// A parser for the next request on a connection, its limits set.
void limit_request(HttpRequestParser& parser);
// The reply that refuses a request the parser failed on: 413 over a limit, 400 otherwise.
HttpReply refusal(const boost::beast::error_code& ec);
// The parsed request, its body moved out; `peer` the client's address.
HttpRequest http_request_of(boost::beast::http::request<boost::beast::http::string_body>& request, std::string peer);

}  // namespace hrr::gateway
