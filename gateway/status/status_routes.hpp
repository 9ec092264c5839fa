#pragma once
// What the status endpoint answers (CONFIG.md §5), with no I/O: a request in,
// a reply out, so every route, the token and every refusal is tested without
// a socket. StatusServer does the HTTP; the gateway supplies the content.
//
//   GET  /                        the live page (GET /?token=T sets the cookie and sends the browser to /)
//   GET  /status                  JSON
//   GET  /metrics                 Prometheus text
//   GET  /snapshot/<screen>.png   that screen's last presented image
//   GET  /settings                the effective codecs, views, scene, display.eye_separation_m
//   POST /settings                a JSON Merge Patch of those; 200 with the effective ones, 400 with error lines

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gateway/settings_control.hpp"
#include "gateway/status/access_token.hpp"
#include "gateway/status/status_server.hpp"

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
};

class StatusRoutes {
public:
    StatusRoutes(StatusContent content, std::optional<AccessToken> token);
    HttpReply operator()(const HttpRequest& request) const;

private:
    HttpReply route(const HttpRequest& request, std::string_view path) const;
    bool authorized(const HttpRequest& request) const;

    StatusContent content_;
    std::optional<AccessToken> token_;
};

// The page of GET /: self-contained (no CDN: a head node may have no internet).
std::string_view status_page_html();

}  // namespace hrr::gateway
