#include "gateway/settings_control.hpp"

#include <algorithm>

#include "common/config/config_loader.hpp"
#include "common/config/json_depth.hpp"

namespace hrr::gateway {

using nlohmann::json;

SettingsControl::SettingsControl(const config::ClusterConfig& config, std::filesystem::path file, Apply apply, Judge judge_post)
    : config_(config), running_(running_settings_of(config)), file_(std::move(file)), apply_(std::move(apply)), judge_post_(std::move(judge_post)) {}

namespace {

// Why `value` at top-level `key` of a patch is not all run-time settings; nothing when it is.
std::vector<std::string> refusals(const std::string& key, const json& value) {
    std::vector<std::string> inside;  // the settings below `key` ("eye_separation_m" for "display")
    for (const char* pointer : run_time_settings) {
        const std::string p(pointer);
        if (p == "/" + key) return {};
        if (p.starts_with("/" + key + "/")) inside.push_back(p.substr(key.size() + 2));
    }
    if (inside.empty()) return {"/" + key + ": not a run-time setting (" + run_time_setting_names() + ")"};
    if (!value.is_object()) return {"/" + key + ": expected an object holding " + inside.front()};
    std::vector<std::string> out;
    for (const auto& [sub, ignored] : value.items())
        if (std::find(inside.begin(), inside.end(), sub) == inside.end())
            out.push_back("/" + key + "/" + sub + ": not a run-time setting (of " + key + ", only " + inside.front() + " is)");
    return out;
}

// Every member of a patch as a JSON pointer, objects and what they hold.
void collect_pointers(const json& value, const std::string& at, std::vector<std::string>& out) {
    if (!value.is_object()) return;
    for (const auto& [key, member] : value.items()) {
        const std::string pointer = at + "/" + config::json_pointer_token(key);
        out.push_back(pointer);
        collect_pointers(member, pointer, out);
    }
}

}  // namespace

json SettingsControl::effective() const {
    const json all = config::to_json(with_settings(config_, running_));
    json shown = json::object();
    for (const char* pointer : run_time_settings) shown[json::json_pointer(pointer)] = all.at(json::json_pointer(pointer));
    return shown;
}

SettingsControl::Outcome SettingsControl::post(std::string_view body) {
    // Before the parse: merging, copying, dumping and destroying a value recurse once a level.
    if (const auto too_deep = config::json_depth_error(body)) return {false, {"/: " + *too_deep}, {}};
    const json patch = json::parse(body, nullptr, false);
    if (patch.is_discarded()) return {false, {"/: the body is not JSON"}, {}};
    return post(patch);
}

SettingsControl::Outcome SettingsControl::post(const json& patch) {
    if (!patch.is_object()) return {false, {"/: expected an object holding any of " + run_time_setting_names()}, {}};
    Outcome refused;
    for (const auto& [key, value] : patch.items())
        for (std::string& why : refusals(key, value)) refused.errors.push_back(std::move(why));
    if (!refused.errors.empty()) return refused;
    json document = config::to_json(with_settings(config_, running_));
    document.merge_patch(patch);
    std::vector<std::string> named;
    collect_pointers(patch, "", named);
    return take(document, file_.parent_path(), true, std::move(named));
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
    json document = config::to_json(with_settings(config_, running_));
    for (const char* pointer : run_time_settings) document[json::json_pointer(pointer)] = reloaded.at(json::json_pointer(pointer));
    return take(document, file_.parent_path(), false);
}

SettingsControl::Outcome SettingsControl::take(const json& document, const std::filesystem::path& base_dir, bool judged,
                                               std::vector<std::string> named) {
    // The run-time settings name no file; the files the rest names were checked when the gateway started
    // (a SIGHUP's file was checked whole as it was read). A token file's mode changed since must not
    // refuse every later POST.
    auto parsed = config::parse_config(document, base_dir, config::NamedFiles::skipped);
    if (!parsed.config) {
        Outcome refused;
        for (const auto& e : parsed.errors) refused.errors.push_back(e.line());
        return refused;
    }
    RunningSettings next = running_settings_of(*parsed.config);
    next.named = std::move(named);
    if (judged && judge_post_)
        if (auto problems = judge_post_(next); !problems.empty()) return {false, std::move(problems), {}};
    Outcome outcome{true, {}, apply_(next)};
    next.named.clear();
    running_ = std::move(next);
    return outcome;
}

}  // namespace hrr::gateway
