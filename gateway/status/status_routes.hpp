#pragma once
// What the status endpoint answers (CONFIG.md §5), with no I/O: a request in,
// a reply out, so every route, the token and every refusal is tested without
// a socket. StatusServer does the HTTP; the gateway supplies the content.
// Before any route: a Host that is not an IP literal, localhost or one of
// status.allowed_hosts gets 403 (no Host: 400), so that a page elsewhere
// cannot reach the endpoint by DNS rebinding; then an address that presented
// 10 wrong tokens within the minute gets 429; then a request without the
// token 401.
//
//   GET  /                        the live page (GET /?token=T sets the cookie and sends the browser to /)
//   GET  /status                  JSON
//   GET  /metrics                 Prometheus text
//   GET  /snapshot/<screen>.png   that screen's last presented image
//   GET  /settings                the effective run-time settings (settings_control.hpp: codecs, views,
//                                 scene, display.eye_separation_m, gateway.tiles)
//   POST /settings                a JSON Merge Patch of those; 200 with the effective ones, 400 with error lines
//   POST /actions                 {"action": "refresh" | "play" | "pause" | "next" | "previous" | "reset_navigation"}: 200 once
//                                 done or queued, 400 for anything else

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gateway/settings_control.hpp"
#include "gateway/status/access_token.hpp"
#include "gateway/status/status_server.hpp"
#include "gateway/status/wrong_token_limiter.hpp"

namespace hrr::gateway {

// Called on the io thread, one request at a time.
struct StatusContent {
    std::function<nlohmann::json()> status;
    std::function<std::string()> metrics;
    std::vector<std::string> screens;  // the names /snapshot knows
    // The screen's last presented image as PNG; null while there is none yet.
    std::function<std::shared_ptr<const std::vector<std::uint8_t>>(const std::string& screen)> snapshot_png;
    std::function<nlohmann::json()> settings;
    std::function<SettingsControl::Outcome(std::string_view body)> post_settings;
    // POST /actions' action: empty when done or queued, else why not (400).
    std::function<std::string(std::string_view action)> action;
};

// Who may ask: status.token_file's token, status.allowed_hosts, and the clock the cookie's expiry and
// the wrong tokens' minute are read from (injected by tests).
struct StatusAccess {
    std::optional<AccessToken> token;
    std::vector<std::string> allowed_hosts;
    std::function<AccessToken::Clock::time_point()> now = [] { return AccessToken::Clock::now(); };
};

// The Host header's host (port, brackets and a trailing dot removed, lower case) is an IP literal,
// localhost, or one of `allowed` compared the same way.
bool host_allowed(std::string_view host_header, const std::vector<std::string>& allowed);

class StatusRoutes {
public:
    StatusRoutes(StatusContent content, StatusAccess access);
    HttpReply operator()(const HttpRequest& request) const;

private:
    HttpReply route(const HttpRequest& request, std::string_view path) const;
    // The credentials of a request, the ?token= of GET / included.
    Presented presented(const HttpRequest& request, std::string_view path, std::string_view query, AccessToken::Clock::time_point now) const;

    StatusContent content_;
    StatusAccess access_;
    struct Lockouts {
        std::mutex mutex;  // the endpoint's sessions run on strands: guarded whatever thread calls
        WrongTokenLimiter limiter;
    };
    std::shared_ptr<Lockouts> wrong_tokens_;
};

// The page of GET /: self-contained (no CDN: a head node may have no internet).
std::string_view status_page_html();

}  // namespace hrr::gateway
