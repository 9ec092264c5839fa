// libFuzzer target: arbitrary bytes as requests to the status endpoint, through the same Beast
// parser and limits the endpoint reads with (gateway/status/http_request.hpp), cut into chunks of a
// size the first byte picks, and every request parsed answered by StatusRoutes: the token (on for
// inputs whose second byte is odd), every route, and POST /settings through a real SettingsControl
// on a valid config, made anew for each input. The answer must be one of the statuses the endpoint
// gives, never 500: a handler that throws (a body nested too deep for a recursive step, a value the
// settings did not expect) is a finding, as are crashes and hangs. The seed corpus holds bodies at
// and beyond the nesting limit (32 levels), so that mutations start there.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <set>
#include <span>

#include "common/config/config_loader.hpp"
#include "gateway/settings_control.hpp"
#include "gateway/status/http_request.hpp"
#include "gateway/status/status_routes.hpp"

using namespace hrr;
using namespace hrr::gateway;

namespace {

const config::ClusterConfig& running_config() {
    static const config::ClusterConfig c = *config::parse_config(config::default_config(), "/").config;
    return c;
}

// Made anew for every input, so that what one POST changed cannot make another input's outcome.
StatusContent content(SettingsControl& settings) {
    static const auto png = std::make_shared<const std::vector<std::uint8_t>>(std::vector<std::uint8_t>{0x89, 'P', 'N', 'G'});
    return {[] { return nlohmann::json{{"link", {{"state", "up"}}}}; },
            [] { return std::string("hrr_uptime_seconds 1\n"); },
            {"front", "floor"},
            [](const std::string& screen) { return screen == "front" ? png : nullptr; },
            [&settings] { return settings.effective(); },
            [&settings](std::string_view body) { return settings.post(body); },
            [](std::string_view action) { return action == "play" ? std::string() : std::string("unknown action"); }};
}

const std::set<unsigned> statuses{200, 303, 400, 401, 403, 404, 405, 413, 415, 429};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 2) return 0;
    SettingsControl settings(running_config(), "/nonexistent-fuzz.json", [](const RunningSettings&) { return std::string("nothing"); });
    // A fixed clock: one input's outcome must not depend on when it runs.
    const StatusRoutes routes(content(settings), StatusAccess{data[1] & 1 ? std::optional(AccessToken("fuzz token 0123456789")) : std::nullopt,
                                                              {"h"},  // the seed corpus names Host: h
                                                              [] { return AccessToken::Clock::time_point(std::chrono::hours(1000)); }});
    const std::size_t chunk = 1 + data[0] % 128;
    std::span<const std::uint8_t> rest(data + 2, size - 2);
    while (!rest.empty()) {  // requests one after another, as on a kept-alive connection
        HttpRequestParser parser;
        limit_request(parser);
        // The header alone first: a put() that completes it stops there, so the body is offered whole, in one
        // put(). Beast 1.81 asserts wrongly (basic_parser.ipp:688, n >= 5) when a body's final chunk "0\r\n"
        // came at the end of one put() and its last CRLF in the next, shorter than 5 bytes: a false assert,
        // fixed upstream (boostorg/beast#2861), compiled out of our release builds (NDEBUG), and the code
        // after it answers need_more, as it should.
        parser.eager(false);
        boost::beast::error_code ec;
        std::size_t offered = std::min(chunk, rest.size());
        while (!rest.empty() && !parser.is_done()) {
            ec = {};
            const std::size_t used = parser.put(boost::asio::buffer(rest.data(), offered), ec);
            rest = rest.subspan(used);
            if (ec == boost::beast::http::error::need_more) {
                // Beast takes a header whole: offer the next chunk with what it left.
                // Nothing beyond what was offered: the input ends mid-request. Beast's own reads call put()
                // again only with more bytes; the same ones again trip Beast 1.81's chunk parser (n >= 5).
                if (offered - used >= rest.size()) return 0;
                offered = parser.is_header_done() ? rest.size() : std::min(offered - used + chunk, rest.size());
                ec = {};
                continue;
            }
            if (ec) break;
            // The body as Beast's own reads give it, all that is there: split chunk by chunk, Beast 1.81's
            // chunked-body parser asserts (basic_parser.ipp:688, n >= 5) on what it looked at before.
            if (parser.is_header_done()) parser.eager(true);
            offered = parser.is_header_done() ? rest.size() : std::min(std::max(chunk, offered - used), rest.size());
        }
        if (ec) {
            if (!statuses.count(refusal(ec).status)) std::abort();
            return 0;  // the endpoint closes the connection after a refusal
        }
        if (!parser.is_done()) {
            parser.put_eof(ec);
            if (ec || !parser.is_done()) return 0;
        }
        HttpRequest request = http_request_of(parser.get(), "192.0.2.7");
        // A handler that throws is answered 500 by the server: here it is a finding, and libFuzzer reports it.
        const HttpReply reply = routes(request);
        if (!statuses.count(reply.status)) std::abort();
        if (!parser.keep_alive()) return 0;
    }
    return 0;
}
