#pragma once
// The run-time settings (CONFIG.md §1 and §5): `codecs`, `views`, `scene`,
// `display.eye_separation_m` and `gateway.tiles` (run_time_settings, the one
// list), changed while the link stays up, by SIGHUP (the file again, which
// then wins over earlier POSTs) or by `POST /settings` (a JSON Merge Patch,
// RFC 7386, onto the running config), and shown by GET /settings. Either is
// validated as the file is, whole, before anything changes; what passes goes
// to `apply` (GatewayCore::apply_settings). No I/O but reading the file.

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"

namespace hrr::gateway {

// What SIGHUP reloads, POST /settings takes and GET /settings shows: JSON pointers into the config.
inline constexpr std::array<const char*, 5> run_time_settings{"/codecs", "/views", "/scene", "/display/eye_separation_m", "/gateway/tiles"};

class SettingsControl {
public:
    // Takes the running config; returns what changed, for the log.
    using Apply = std::function<std::string(const config::ClusterConfig& next)>;
    SettingsControl(config::ClusterConfig running, std::filesystem::path file, Apply apply);

    struct Outcome {
        bool applied = false;
        std::vector<std::string> errors;  // `<JSON pointer>: <reason>`, when refused
        std::string changed;              // when applied: what changed ("nothing" when nothing did)
    };
    Outcome post(const nlohmann::json& patch);
    Outcome post(std::string_view body);  // the request body as it came
    Outcome reload();                     // SIGHUP

    // The run-time settings as they run now.
    nlohmann::json effective() const;
    const config::ClusterConfig& running() const { return running_; }

private:
    Outcome take(const nlohmann::json& document, const std::filesystem::path& base_dir);

    config::ClusterConfig running_;
    std::filesystem::path file_;
    Apply apply_;
};

}  // namespace hrr::gateway
