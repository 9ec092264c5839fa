#pragma once
// PROTOCOL.md "Parameters": what a PARAMETER_INFO may announce and which values
// its kind and range allow. One definition serves the decoder (a peer's
// PARAMETER_INFO), the session (a PARAMETER against what was announced), the
// reference server and the gateway's POST /settings, so that none of them
// accepts a value that another would refuse.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::protocol {

// `[a-z0-9_]+`, at most 64 bytes.
bool is_valid_parameter_name(std::string_view name);

// A choice's labels, in order ('\n' separates them); empty for other kinds.
std::vector<std::string> choice_labels(const ParameterInfo& info);

// What is wrong with an announcement on its own (nullopt: nothing), the value included.
std::optional<std::string> parameter_info_problem(const ParameterInfo& info);

// What is wrong with setting `value` on a parameter announced as `info`.
std::optional<std::string> parameter_value_problem(const ParameterInfo& info, const ParameterValue& value);

// The ids, kinds, ranges, names and choices that never change within a connection.
bool same_parameter(const ParameterInfo& a, const ParameterInfo& b);

}  // namespace hrr::protocol
