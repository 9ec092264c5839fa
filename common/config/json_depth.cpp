#include "common/config/json_depth.hpp"

namespace hrr::config {

std::optional<std::size_t> json_too_deep_at(std::string_view text, int max_depth) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
            continue;
        }
        switch (c) {
            case '"': in_string = true; break;
            case '[':
            case '{':
                if (++depth > max_depth) return i;
                break;
            case ']':
            case '}':
                // More closing than opening brackets is a syntax error, the parser's to report.
                if (depth > 0) --depth;
                break;
            default: break;
        }
    }
    return std::nullopt;
}

std::optional<std::string> json_depth_error(std::string_view text) {
    const auto at = json_too_deep_at(text);
    if (!at) return std::nullopt;
    return "objects and arrays nest deeper than " + std::to_string(max_json_depth) + " levels at byte " + std::to_string(*at);
}

}  // namespace hrr::config
