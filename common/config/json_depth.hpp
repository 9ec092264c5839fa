#pragma once
// How deeply a JSON text nests, found before any recursive code sees it (CONFIG.md §5: a body whose
// objects and arrays nest deeper than 32 levels, the outermost being level 1, gets 400). nlohmann's
// parser is iterative, but copying, merging, dumping and destroying a value recurse once a level: a
// peer who sends 20 000 brackets must never reach them. A scan of the bytes, no parse and no I/O:
// brackets inside strings do not count, and whether the text is valid JSON is the parser's business.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace hrr::config {

constexpr int max_json_depth = 32;

// The byte offset of the first bracket that opens level `max_depth + 1`; nullopt when none does.
std::optional<std::size_t> json_too_deep_at(std::string_view text, int max_depth = max_json_depth);
// The reason, for an error line: "objects and arrays nest deeper than 32 levels at byte N".
std::optional<std::string> json_depth_error(std::string_view text);

}  // namespace hrr::config
