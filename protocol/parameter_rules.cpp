#include "protocol/parameter_rules.hpp"

#include <cmath>

#include "protocol/message_validation.hpp"

namespace hrr::protocol {
namespace {

bool is_whole(double v) { return std::isfinite(v) && std::trunc(v) == v; }

std::string number(double v) {
    std::string text = std::to_string(v);
    while (text.size() > 1 && text.back() == '0') text.pop_back();
    if (!text.empty() && text.back() == '.') text.pop_back();
    return text;
}

std::optional<std::string> range_problem(const ParameterInfo& info) {
    if (!std::isfinite(info.min) || !std::isfinite(info.max)) return "min or max is not finite";
    switch (info.kind) {
        case ParameterKind::boolean:
            if (info.min != 0.0 || info.max != 1.0) return "a bool has min 0 and max 1";
            return std::nullopt;
        case ParameterKind::integer:
            if (!is_whole(info.min) || !is_whole(info.max) || info.min > info.max)
                return "an integer's min and max are whole numbers, min <= max";
            return std::nullopt;
        case ParameterKind::floating:
            if (info.min > info.max) return "a float's min is above its max";
            return std::nullopt;
        case ParameterKind::plane:
            if (info.min != 0.0 || info.max != 0.0) return "a plane has min 0 and max 0";
            return std::nullopt;
        case ParameterKind::choice: {
            const auto labels = choice_labels(info);
            if (labels.empty()) return "a choice has no choices";
            for (const auto& l : labels)
                if (l.empty()) return "a choice's label is empty";
            if (info.min != 0.0 || info.max != static_cast<double>(labels.size() - 1))
                return "a choice of " + std::to_string(labels.size()) + " has min 0 and max " + std::to_string(labels.size() - 1);
            return std::nullopt;
        }
    }
    return "kind is unknown";
}

}  // namespace

bool is_valid_parameter_name(std::string_view name) {
    if (name.empty() || name.size() > max_parameter_name_bytes) return false;
    for (char c : name)
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
    return true;
}

std::vector<std::string> choice_labels(const ParameterInfo& info) {
    std::vector<std::string> labels;
    if (info.kind != ParameterKind::choice) return labels;
    std::size_t start = 0;
    while (true) {
        const std::size_t end = info.choices.find('\n', start);
        labels.push_back(info.choices.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos) break;
        start = end + 1;
    }
    return labels;
}

std::optional<std::string> parameter_info_problem(const ParameterInfo& info) {
    if (info.parameter_count > max_parameters) return "parameter_count " + std::to_string(info.parameter_count) + " is over 256";
    for (const std::string* s : {&info.name, &info.label, &info.choices}) {
        if (s->size() > max_string_bytes) return "a string is over 1024 bytes";
        if (!is_valid_utf8(*s)) return "a string is not valid UTF-8";
    }
    if (info.parameter_count == 0) {
        if (info.parameter_id != 0 || info.kind != ParameterKind::boolean || !info.name.empty())
            return "parameter_count 0 comes with id 0, kind 0 and an empty name";
        return std::nullopt;
    }
    if (info.parameter_id >= info.parameter_count)
        return "parameter_id " + std::to_string(info.parameter_id) + " is not below parameter_count " +
               std::to_string(info.parameter_count);
    if (!is_valid_parameter_name(info.name)) return "name '" + info.name.substr(0, 80) + "' is not [a-z0-9_]+ of at most 64 bytes";
    if (info.kind != ParameterKind::choice && !info.choices.empty()) return "choices are given for a " + std::string(to_string(info.kind));
    if (auto problem = range_problem(info)) return "'" + info.name + "': " + *problem;
    if (auto problem = parameter_value_problem(info, info.value)) return "'" + info.name + "' value: " + *problem;
    return std::nullopt;
}

std::optional<std::string> parameter_value_problem(const ParameterInfo& info, const ParameterValue& value) {
    for (double v : value)
        if (!std::isfinite(v)) return std::string("a component is not finite");
    if (info.kind != ParameterKind::plane && (value[1] != 0.0 || value[2] != 0.0 || value[3] != 0.0))
        return std::string("only value[0] is used by a ") + to_string(info.kind);
    const double v = value[0];
    switch (info.kind) {
        case ParameterKind::boolean:
            if (v != 0.0 && v != 1.0) return "a bool is 0 or 1, not " + number(v);
            return std::nullopt;
        case ParameterKind::integer:
        case ParameterKind::choice:
            if (!is_whole(v) || v < info.min || v > info.max)
                return number(v) + " is not a whole number in [" + number(info.min) + ", " + number(info.max) + "]";
            return std::nullopt;
        case ParameterKind::floating:
            if (v < info.min || v > info.max) return number(v) + " is outside [" + number(info.min) + ", " + number(info.max) + "]";
            return std::nullopt;
        case ParameterKind::plane: {
            const double length = std::sqrt(value[0] * value[0] + value[1] * value[1] + value[2] * value[2]);
            if (length == 0.0 && value[3] == 0.0) return std::nullopt;  // no plane
            if (std::abs(length - 1.0) > 1e-6) return "a plane's normal (a, b, c) has length " + number(length) + ", not 1";
            return std::nullopt;
        }
    }
    return std::string("kind is unknown");
}

bool same_parameter(const ParameterInfo& a, const ParameterInfo& b) {
    return a.parameter_id == b.parameter_id && a.parameter_count == b.parameter_count && a.kind == b.kind &&
           a.min == b.min && a.max == b.max && a.name == b.name && a.choices == b.choices;
}

}  // namespace hrr::protocol
