#pragma once
// The run-time settings (CONFIG.md §1 and §5: running_settings.hpp, the one
// list), changed while the link stays up, by SIGHUP (the file again, which
// then wins over earlier POSTs) or by `POST /settings` (a JSON Merge Patch,
// RFC 7386, onto the running config), and shown by GET /settings. Either is
// validated as the file is, whole, before anything changes; what passes goes
// to `apply` (GatewayCore::apply_settings). It owns the running settings; the
// rest of the config is the gateway's, fixed from start. No I/O but reading the file.

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "gateway/running_settings.hpp"

namespace hrr::gateway {

class SettingsControl {
public:
    // Takes the settings to run from now on; returns what changed, for the log.
    using Apply = std::function<std::string(const RunningSettings& next)>;
    // What a POST's settings would make the remote refuse (CONFIG.md §5: a parameter the server did not
    // announce, or a value it does not allow: 400, nothing sent); a SIGHUP's file is not judged so.
    using Judge = std::function<std::vector<std::string>(const RunningSettings& next)>;
    // `config`: the gateway's (it must outlive this); its run-time settings are the first running ones.
    SettingsControl(const config::ClusterConfig& config, std::filesystem::path file, Apply apply, Judge judge_post = nullptr);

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
    const RunningSettings& running() const { return running_; }

private:
    Outcome take(const nlohmann::json& document, const std::filesystem::path& base_dir, bool judged, std::vector<std::string> named = {});

    const config::ClusterConfig& config_;
    RunningSettings running_;
    std::filesystem::path file_;
    Apply apply_;
    Judge judge_post_;
};

}  // namespace hrr::gateway
