#include "gateway/status/status_routes.hpp"

#include <algorithm>
#include <cctype>

#include <spdlog/spdlog.h>

#include "common/config/json_depth.hpp"
#include "common/net/host_port.hpp"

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

// "Example.org.:9100" → "example.org", "[::1]:80" → "::1"; as CONFIG.md §3 compares status.allowed_hosts.
std::string comparable_host(std::string_view host) {
    if (host.starts_with('[')) {
        const auto close = host.find(']');
        host = close == std::string_view::npos ? host.substr(1) : host.substr(1, close - 1);
    } else if (const auto colon = host.find(':'); colon != std::string_view::npos && host.find(':', colon + 1) == std::string_view::npos) {
        host = host.substr(0, colon);
    }
    if (host.ends_with('.')) host.remove_suffix(1);
    std::string out(host);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

Presented stronger(Presented a, Presented b) {
    if (a == Presented::right || b == Presented::right) return Presented::right;
    return a == Presented::wrong || b == Presented::wrong ? Presented::wrong : Presented::none;
}

HttpReply unauthorized(unsigned status, std::string_view why) {
    HttpReply refused = error_reply(status, why);
    if (status == 401) refused.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"hrr-gateway\"");
    if (status == 429) refused.headers.emplace_back("Retry-After", std::to_string(WrongTokenLimiter::window.count()));
    return refused;
}

}  // namespace

bool host_allowed(std::string_view host_header, const std::vector<std::string>& allowed) {
    const std::string host = comparable_host(host_header);
    if (host.empty()) return false;
    if (host == "localhost" || is_ip_literal(host)) return true;
    return std::any_of(allowed.begin(), allowed.end(), [&](const std::string& name) { return comparable_host(name) == host; });
}

StatusRoutes::StatusRoutes(StatusContent content, StatusAccess access)
    : content_(std::move(content)), access_(std::move(access)), wrong_tokens_(std::make_shared<Lockouts>()) {}

Presented StatusRoutes::presented(const HttpRequest& r, std::string_view path, std::string_view query, AccessToken::Clock::time_point now) const {
    Presented p = stronger(access_.token->judge_authorization(r.authorization), access_.token->judge_cookie_header(r.cookie, now));
    if (path == "/" && r.method == "GET")
        if (const auto given = query_value(query, "token")) p = stronger(p, access_.token->matches(*given) ? Presented::right : Presented::wrong);
    return p;
}

HttpReply StatusRoutes::operator()(const HttpRequest& r) const {
    // DNS rebinding: a page elsewhere whose name now points here still sends its own name as Host.
    if (!r.host || r.host->empty()) return error_reply(400, "a request needs its Host header");
    if (!host_allowed(*r.host, access_.allowed_hosts))
        return error_reply(403, "this endpoint answers requests for IP addresses, localhost and status.allowed_hosts, not '" +
                                    r.host->substr(0, 100) + "'");
    const std::string_view target = r.target;
    const auto question = target.find('?');
    const std::string_view path = target.substr(0, question);
    const std::string_view query = question == std::string_view::npos ? std::string_view{} : target.substr(question + 1);
    if (!access_.token) return route(r, path);

    const auto now = access_.now();
    const Presented p = presented(r, path, query, now);
    if (p != Presented::right) {
        bool locked_out = false;
        {
            std::lock_guard lock(wrong_tokens_->mutex);
            locked_out = wrong_tokens_->limiter.locked_out(r.peer, now);
            if (p == Presented::wrong && wrong_tokens_->limiter.note_wrong(r.peer, now))
                spdlog::warn("status endpoint: {} wrong tokens from {} within a minute: it gets 429 until the minute has passed",
                             WrongTokenLimiter::allowed_per_window, r.peer.empty() ? "an unknown address" : r.peer);
        }
        if (locked_out) return unauthorized(429, "too many wrong tokens from this address: try again in a minute");
        if (p == Presented::wrong) return unauthorized(401, "wrong token");
        return unauthorized(401, "this endpoint needs its token: 'Authorization: Bearer <token>', or open /?token=<token>");
    }
    // A browser cannot send a header from its address bar: the token in the query sets a cookie,
    // and the browser goes on to the page without the token in its address.
    if (path == "/" && r.method == "GET" && query_value(query, "token"))
        return {303, "text/plain", "to /\n", {{"Set-Cookie", access_.token->set_cookie_value(now)}, {"Location", "/"}}};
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
    if (path == "/actions" && content_.action) {
        if (r.method != "POST") return only("POST");
        if (!r.content_type.starts_with("application/json")) return error_reply(415, "POST /actions takes Content-Type: application/json");
        if (const auto too_deep = config::json_depth_error(r.body)) return json_reply(400, {{"errors", {"/: " + *too_deep}}});
        const auto body = nlohmann::json::parse(r.body, nullptr, false);
        if (body.is_discarded() || !body.is_object() || body.size() != 1 || !body.contains("action") || !body["action"].is_string())
            return json_reply(400, {{"errors", {"/: expected {\"action\": \"refresh\" | \"play\" | \"pause\" | \"next\" | \"previous\" | \"reset_navigation\"}"}}});
        const std::string action = body["action"].get<std::string>();
        if (const std::string refused = content_.action(action); !refused.empty()) return json_reply(400, {{"errors", {"/action: " + refused}}});
        return json_reply(200, {{"action", action}, {"done", true}});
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
    return error_reply(404, "no such endpoint: see / , /status, /metrics, /settings, /actions, /snapshot/<screen>.png");
}

}  // namespace hrr::gateway
