#pragma once
// ../shared/CONFIG.md §3 as code: JSON text → ClusterConfig, or every error
// with its JSON pointer; and back, for --print-default-config and for
// showing the effective settings. Pure: it reads no file except to check
// that the files the config names exist.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "common/config/cluster_config.hpp"
#include "common/config/json_reader.hpp"

namespace hrr::config {

struct LoadResult {
    std::optional<ClusterConfig> config;  // set exactly when errors is empty
    ConfigErrors errors;
};

// Which of the files a config names this process looks at (CONFIG.md §3a).
enum class NamedFiles {
    checked,      // hrr-gateway, hrr-launch (the head node): each exists, the token file's content and mode pass
    meshes_only,  // a display node: only the meshes it loads; it needs neither the token nor the keys
    skipped,      // --check-config --skip-files: none (a config prepared on another machine, a shipped example)
};

// `base_dir` resolves the relative paths of files the config names (CONFIG.md §1). A text nested
// deeper than max_json_depth is refused before it is parsed.
LoadResult parse_config(std::string_view text, const std::filesystem::path& base_dir, NamedFiles files = NamedFiles::checked);
LoadResult parse_config(const nlohmann::json& document, const std::filesystem::path& base_dir, NamedFiles files = NamedFiles::checked);

// nullopt when the file cannot be read (exit 1 for --check-config); `why` says why.
std::optional<LoadResult> load_config_file(const std::filesystem::path& file, std::string* why, NamedFiles files = NamedFiles::checked);

// What every program of the cluster does with its --config file (CONFIG.md §1: "every process refuses
// to start on an invalid file with the same lines"): the config, or the reasons on stderr, one line per
// error (`<JSON pointer>: <reason>`), and `exit_code` set to 0 valid, 2 invalid, 1 unreadable.
std::optional<ClusterConfig> load_or_report(const std::filesystem::path& file, std::string_view program, int& exit_code,
                                            NamedFiles files = NamedFiles::checked);

// Every key, as the file would write it (paths as resolved).
nlohmann::json to_json(const ClusterConfig& config);
// A complete, valid config with every default: one node, one screen, a remote to connect to.
nlohmann::json default_config();

// What `remote.insecure` and `status.insecure` let through in this config, one sentence each, for the
// log at every start (CONFIG.md §3a); empty when they allow nothing that is otherwise refused.
std::vector<std::string> insecure_exposures(const ClusterConfig& config);

// "4 screens on 4 nodes, layout cubemap5"
std::string summary(const ClusterConfig& config);

}  // namespace hrr::config
