#pragma once
// The remote's parameters as the gateway keeps them (PROTOCOL.md "Parameters", CONFIG.md §3
// `scene.parameters`): what the server announced on the current link (or the last one while it is
// down), with the values it last confirmed; which PARAMETERs the running settings call for, once the
// server's list is whole and again after every reconnect; and whether a POST's values are ones the
// server would take. No I/O: messages out, the caller sends them.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "protocol/messages.hpp"

namespace hrr::gateway {

using ParameterSettings = std::map<std::string, config::ParameterSetting>;

// Why `setting` is not a value the announced `info` allows (its JSON shape against the kind, then
// PROTOCOL.md's rules); nullopt when it is. Its value on the wire otherwise.
std::optional<std::string> setting_problem(const protocol::ParameterInfo& info, const config::ParameterSetting& setting);

class RemoteParameters {
public:
    // A new link: its server announces its list again (ids may differ; names map them).
    void link_up();
    // A PARAMETER_INFO (already checked by the session). Returns what `wanted` asks of this server
    // once its list is whole: a PARAMETER for each name it announced and `wanted` sets.
    std::vector<protocol::Parameter> announced(const protocol::ParameterInfo& info, const ParameterSettings& wanted);
    // The PARAMETERs that take the running settings from `was` to `next` (none while the list is not whole).
    // A name whose setting changed loses what the wand set for it.
    std::vector<protocol::Parameter> changed(const ParameterSettings& was, const ParameterSettings& next);
    // For POST /settings: what is wrong with the entries `next` adds or changes over `was`, judged
    // against the current list (or the last one while the link is down); empty: all good.
    std::vector<std::string> problems(const ParameterSettings& was, const ParameterSettings& next) const;
    // A value set from inside the CAVE (the wand's cut): it wins over the settings' value of that name
    // until a POST or SIGHUP changes that one, and is set again after a reconnect. The PARAMETER to
    // send, when the server offers `name` and allows the value.
    std::optional<protocol::Parameter> set_by_wand(const std::string& name, const config::ParameterSetting& setting);
    // A POST named `name` (whatever its value): the operator's word wins over the wand's. The PARAMETER
    // that puts the setting back in force, when the wand had set another and the server can take it.
    std::optional<protocol::Parameter> named_by_operator(const std::string& name, const ParameterSettings& settings);
    // The value in force for `name`: the wand's, else the settings'.
    std::optional<config::ParameterSetting> wanted(const std::string& name, const ParameterSettings& settings) const;
    // A plane parameter the server offers under `name` (the nodes then hide what it cuts away).
    bool offers_plane(const std::string& name) const;
    // Names `wanted` sets that this server never announced, each once per name (for the log).
    std::vector<std::string> newly_unknown(const ParameterSettings& wanted);

    bool complete() const { return count_ && known_.size() == *count_; }
    // The list in id order, values as the server last confirmed them.
    std::vector<protocol::ParameterInfo> list() const;

private:
    std::optional<protocol::Parameter> message_for(const std::string& name, const config::ParameterSetting& setting) const;
    const protocol::ParameterInfo* by_name(const std::string& name) const;

    std::optional<std::uint16_t> count_;                      // parameter_count of the link's announcements
    std::map<std::uint16_t, protocol::ParameterInfo> known_;  // by id
    std::set<std::string> reported_unknown_;
    ParameterSettings set_by_wand_;
};

}  // namespace hrr::gateway
