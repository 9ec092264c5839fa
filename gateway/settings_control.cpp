#include "gateway/settings_control.hpp"

#include "common/config/config_loader.hpp"
#include "common/config/json_depth.hpp"

namespace hrr::gateway {

using nlohmann::json;

SettingsControl::SettingsControl(config::ClusterConfig running, std::filesystem::path file, Apply apply)
    : running_(std::move(running)), file_(std::move(file)), apply_(std::move(apply)) {}

json SettingsControl::effective() const {
    const json all = config::to_json(running_);
    return {{"codecs", all.at("codecs")},
            {"views", all.at("views")},
            {"scene", all.at("scene")},
            {"display", {{"eye_separation_m", all.at("display").at("eye_separation_m")}}}};
}

SettingsControl::Outcome SettingsControl::post(std::string_view body) {
    // Before the parse: merging, copying, dumping and destroying a value recurse once a level.
    if (const auto too_deep = config::json_depth_error(body)) return {false, {"/: " + *too_deep}, {}};
    const json patch = json::parse(body, nullptr, false);
    if (patch.is_discarded()) return {false, {"/: the body is not JSON"}, {}};
    return post(patch);
}

SettingsControl::Outcome SettingsControl::post(const json& patch) {
    if (!patch.is_object()) return {false, {"/: expected an object holding any of codecs, views, scene, display.eye_separation_m"}, {}};
    Outcome refused;
    for (const auto& [key, value] : patch.items()) {
        if (key == "codecs" || key == "views" || key == "scene") continue;
        if (key == "display" && value.is_object()) {
            for (const auto& [display_key, ignored] : value.items())
                if (display_key != "eye_separation_m")
                    refused.errors.push_back("/display/" + display_key + ": not a run-time setting (of display, only eye_separation_m is)");
            continue;
        }
        refused.errors.push_back("/" + key + ": not a run-time setting (codecs, views, scene, display.eye_separation_m)");
    }
    if (!refused.errors.empty()) return refused;
    json document = config::to_json(running_);
    document.merge_patch(patch);
    return take(document, file_.parent_path());
}

SettingsControl::Outcome SettingsControl::reload() {
    std::string why;
    const auto loaded = config::load_config_file(file_, &why);
    if (!loaded) return {false, {why}, {}};
    if (!loaded->config) {
        Outcome refused;
        for (const auto& e : loaded->errors) refused.errors.push_back(e.line());
        return refused;
    }
    // Only the run-time settings change: the rest of the running config stays as it started. The merged
    // config is validated before anything is applied, so the core and effective() never disagree.
    const json reloaded = config::to_json(*loaded->config);
    json document = config::to_json(running_);
    for (const char* key : {"codecs", "views", "scene"}) document[key] = reloaded.at(key);
    document["display"]["eye_separation_m"] = reloaded.at("display").at("eye_separation_m");
    document["gateway"]["tiles"] = reloaded.at("gateway").at("tiles");
    return take(document, file_.parent_path());
}

SettingsControl::Outcome SettingsControl::take(const json& document, const std::filesystem::path& base_dir) {
    // The run-time settings name no file; the files the rest names were checked when the gateway started
    // (a SIGHUP's file was checked whole as it was read). A token file's mode changed since must not
    // refuse every later POST.
    auto parsed = config::parse_config(document, base_dir, config::NamedFiles::skipped);
    if (!parsed.config) {
        Outcome refused;
        for (const auto& e : parsed.errors) refused.errors.push_back(e.line());
        return refused;
    }
    Outcome outcome{true, {}, apply_(*parsed.config)};
    running_ = std::move(*parsed.config);
    return outcome;
}

}  // namespace hrr::gateway
