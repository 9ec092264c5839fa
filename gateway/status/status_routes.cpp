#include "gateway/status/status_routes.hpp"

#include <algorithm>

namespace hrr::gateway {

using nlohmann::json;

namespace {

// A peer's bytes (a path, a screen name) may not be UTF-8: they are replaced, never a reason to throw.
HttpReply json_reply(unsigned status, const json& body) {
    return {status, "application/json", body.dump(1, ' ', false, json::error_handler_t::replace) + "\n", {}};
}
HttpReply error_reply(unsigned status, std::string_view why) { return json_reply(status, {{"error", why}}); }

// "%41b" → "Ab"; nullopt for a broken escape.
std::optional<std::string> percent_decoded(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] != '%') out += s[i];  // '+' stays '+': a token pasted into the address as it is
        else {
            const auto hex = [](char c) -> int {
                if (c >= '0' && c <= '9') return c - '0';
                if (c >= 'a' && c <= 'f') return c - 'a' + 10;
                if (c >= 'A' && c <= 'F') return c - 'A' + 10;
                return -1;
            };
            if (i + 2 >= s.size()) return std::nullopt;
            const int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
            if (hi < 0 || lo < 0) return std::nullopt;
            out += char(hi * 16 + lo);
            i += 2;
        }
    }
    return out;
}

// The value of `name` in a query string "a=1&b=2".
std::optional<std::string> query_value(std::string_view query, std::string_view name) {
    while (!query.empty()) {
        const auto end = query.find('&');
        const std::string_view pair = query.substr(0, end);
        query = end == std::string_view::npos ? std::string_view{} : query.substr(end + 1);
        const auto equals = pair.find('=');
        if (pair.substr(0, equals) == name) return percent_decoded(equals == std::string_view::npos ? "" : pair.substr(equals + 1));
    }
    return std::nullopt;
}

}  // namespace

StatusRoutes::StatusRoutes(StatusContent content, std::optional<AccessToken> token) : content_(std::move(content)), token_(std::move(token)) {}

bool StatusRoutes::authorized(const HttpRequest& r) const {
    if (!token_) return true;
    return token_->matches_authorization(r.authorization) || token_->matches_cookie_header(r.cookie);
}

HttpReply StatusRoutes::operator()(const HttpRequest& r) const {
    const std::string_view target = r.target;
    const auto question = target.find('?');
    const std::string_view path = target.substr(0, question);
    const std::string_view query = question == std::string_view::npos ? std::string_view{} : target.substr(question + 1);
    if (token_ && path == "/" && r.method == "GET") {
        // A browser cannot send a header from its address bar: the token in the query sets a cookie,
        // and the browser goes on to the page without the token in its address.
        if (const auto given = query_value(query, "token")) {
            if (!token_->matches(*given)) {
                HttpReply refused = error_reply(401, "wrong token");
                refused.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"hrr-gateway\"");
                return refused;
            }
            return {303, "text/plain", "to /\n", {{"Set-Cookie", token_->set_cookie_value()}, {"Location", "/"}}};
        }
    }
    if (!authorized(r)) {
        HttpReply refused = error_reply(401, "this endpoint needs its token: 'Authorization: Bearer <token>', or open /?token=<token>");
        refused.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"hrr-gateway\"");
        return refused;
    }
    return route(r, path);
}

HttpReply StatusRoutes::route(const HttpRequest& r, std::string_view path) const {
    const bool get = r.method == "GET";
    const auto only = [&](const char* allowed) {
        HttpReply refused = error_reply(405, std::string("allowed here: ") + allowed);
        refused.headers.emplace_back("Allow", allowed);
        return refused;
    };
    if (path == "/") return get ? HttpReply{200, "text/html; charset=utf-8", std::string(status_page_html()), {}} : only("GET");
    if (path == "/status") return get ? json_reply(200, content_.status()) : only("GET");
    if (path == "/metrics") return get ? HttpReply{200, "text/plain; version=0.0.4; charset=utf-8", content_.metrics(), {}} : only("GET");
    if (path == "/settings") {
        if (get) return json_reply(200, content_.settings());
        if (r.method != "POST") return only("GET, POST");
        // A page elsewhere can send a form or a no-cors fetch without asking (text/plain, forms), but not
        // application/json: that needs a preflight, which this endpoint does not answer.
        if (!r.content_type.starts_with("application/json"))
            return error_reply(415, "POST /settings takes Content-Type: application/json");
        const SettingsControl::Outcome outcome = content_.post_settings(r.body);
        if (!outcome.applied) return json_reply(400, {{"errors", outcome.errors}});
        return json_reply(200, content_.settings());
    }
    constexpr std::string_view snapshot_prefix = "/snapshot/", png = ".png";
    if (path.starts_with(snapshot_prefix) && path.ends_with(png) && path.size() > snapshot_prefix.size() + png.size()) {
        if (!get) return only("GET");
        const std::string screen(path.substr(snapshot_prefix.size(), path.size() - snapshot_prefix.size() - png.size()));
        if (std::find(content_.screens.begin(), content_.screens.end(), screen) == content_.screens.end())
            return error_reply(404, "no screen '" + screen + "' in the config");
        const auto image = content_.snapshot_png(screen);
        if (!image) return error_reply(404, "screen '" + screen + "' has presented no image yet");
        return {200, "image/png", std::string(image->begin(), image->end()), {}};
    }
    return error_reply(404, "no such endpoint: see / , /status, /metrics, /settings, /snapshot/<screen>.png");
}

}  // namespace hrr::gateway
