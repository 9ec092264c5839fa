#include "gateway/remote_parameters.hpp"

#include "protocol/parameter_rules.hpp"

namespace hrr::gateway {

using config::ParameterSetting;
using protocol::ParameterKind;

std::optional<std::string> setting_problem(const protocol::ParameterInfo& info, const ParameterSetting& setting) {
    const bool shape_fits = info.kind == ParameterKind::boolean ? setting.shape == ParameterSetting::Shape::boolean
                            : info.kind == ParameterKind::plane ? setting.shape == ParameterSetting::Shape::plane
                                                                : setting.shape == ParameterSetting::Shape::number;
    if (!shape_fits) {
        const char* wanted = info.kind == ParameterKind::boolean ? "true or false"
                             : info.kind == ParameterKind::plane ? "a plane [a, b, c, d]"
                                                                 : "a number";
        return std::string("the server's ") + protocol::to_string(info.kind) + " '" + info.name + "' takes " + wanted;
    }
    if (auto problem = protocol::parameter_value_problem(info, setting.value)) return "'" + info.name + "': " + *problem;
    return std::nullopt;
}

void RemoteParameters::link_up() {
    count_.reset();
    known_.clear();
}

const protocol::ParameterInfo* RemoteParameters::by_name(const std::string& name) const {
    for (const auto& [id, info] : known_)
        if (info.name == name) return &info;
    return nullptr;
}

std::optional<protocol::Parameter> RemoteParameters::message_for(const std::string& name, const ParameterSetting& setting) const {
    const protocol::ParameterInfo* info = by_name(name);
    if (!info || setting_problem(*info, setting)) return std::nullopt;  // a file's value the server would refuse: logged, not sent
    return protocol::Parameter{info->parameter_id, setting.value};
}

std::vector<protocol::Parameter> RemoteParameters::announced(const protocol::ParameterInfo& info, const ParameterSettings& wanted) {
    const bool was_complete = complete();
    count_ = info.parameter_count;
    if (info.parameter_count > 0) known_[info.parameter_id] = info;
    std::vector<protocol::Parameter> out;
    if (was_complete || !complete()) return out;  // a confirmation, or the list still coming
    ParameterSettings in_force = set_by_wand_;
    in_force.insert(wanted.begin(), wanted.end());  // keeps the wand's where both name one
    for (const auto& [name, setting] : in_force)
        if (auto m = message_for(name, setting)) out.push_back(*m);
    return out;
}

std::vector<protocol::Parameter> RemoteParameters::changed(const ParameterSettings& was, const ParameterSettings& next) {
    std::vector<protocol::Parameter> out;
    for (const auto& [name, setting] : was)
        if (!next.count(name)) set_by_wand_.erase(name);  // `null` in a POST: that one is no longer sent, the wand's value neither
    for (const auto& [name, setting] : next) {
        const auto before = was.find(name);
        if (before != was.end() && before->second == setting) continue;
        set_by_wand_.erase(name);  // the operator's word is newer
        if (!complete()) continue;
        if (auto m = message_for(name, setting)) out.push_back(*m);
    }
    return out;
}

std::optional<protocol::Parameter> RemoteParameters::set_by_wand(const std::string& name, const ParameterSetting& setting) {
    auto m = message_for(name, setting);
    if (m) set_by_wand_[name] = setting;
    return m;
}

std::optional<protocol::Parameter> RemoteParameters::named_by_operator(const std::string& name, const ParameterSettings& settings) {
    if (!set_by_wand_.erase(name)) return std::nullopt;
    const auto setting = settings.find(name);
    if (setting == settings.end() || !complete()) return std::nullopt;
    return message_for(name, setting->second);
}

std::optional<ParameterSetting> RemoteParameters::wanted(const std::string& name, const ParameterSettings& settings) const {
    if (const auto w = set_by_wand_.find(name); w != set_by_wand_.end()) return w->second;
    if (const auto s = settings.find(name); s != settings.end()) return s->second;
    return std::nullopt;
}

bool RemoteParameters::offers_plane(const std::string& name) const {
    const protocol::ParameterInfo* info = by_name(name);
    return info && info->kind == ParameterKind::plane;
}

std::vector<std::string> RemoteParameters::problems(const ParameterSettings& was, const ParameterSettings& next) const {
    std::vector<std::string> out;
    for (const auto& [name, setting] : next) {
        const auto before = was.find(name);
        if (before != was.end() && before->second == setting) continue;
        const std::string where = "/scene/parameters/" + name + ": ";
        const protocol::ParameterInfo* info = by_name(name);
        if (!info) {
            out.push_back(where + (known_.empty() && !count_ ? "the server has not announced its parameters" : "the server announced no such parameter"));
            continue;
        }
        if (auto problem = setting_problem(*info, setting)) out.push_back(where + *problem);
    }
    return out;
}

std::vector<std::string> RemoteParameters::newly_unknown(const ParameterSettings& wanted) {
    std::vector<std::string> out;
    if (!complete()) return out;
    for (const auto& [name, setting] : wanted)
        if (!by_name(name) && reported_unknown_.insert(name).second) out.push_back(name);
    return out;
}

std::vector<protocol::ParameterInfo> RemoteParameters::list() const {
    std::vector<protocol::ParameterInfo> out;
    for (const auto& [id, info] : known_) out.push_back(info);
    return out;
}

}  // namespace hrr::gateway
