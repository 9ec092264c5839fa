#pragma once
// Reads one JSON object into typed fields, collecting every error with its
// JSON pointer instead of stopping at the first, as `--check-config` reports
// them ("/screens/3/bottom_left: expected an array of 3 finite numbers").
// Missing keys keep the field's default; a wrong value is reported and the
// default stays, so one run shows every mistake. Keys no read asked about
// are reported as unknown, with the nearest known key suggested.

#include <nlohmann/json.hpp>

#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/math/mat4.hpp"

namespace hrr::config {

struct ConfigError {
    std::string pointer;  // "" is the document, written "/"
    std::string reason;
    std::string line() const { return (pointer.empty() ? "/" : pointer) + ": " + reason; }
};
using ConfigErrors = std::vector<ConfigError>;

// RFC 6901: "~" → "~0", "/" → "~1".
std::string json_pointer_token(const std::string& key);
// The known name nearest to `key` by edit distance, when near enough to be a typo.
std::optional<std::string> nearest_name(const std::string& key, const std::vector<std::string>& known);

class ObjectReader {
public:
    // `object` may be null (the key was absent: every field keeps its default).
    ObjectReader(const nlohmann::json* object, std::string pointer, ConfigErrors& errors);
    ObjectReader(const ObjectReader&) = delete;
    ObjectReader& operator=(const ObjectReader&) = delete;
    // Reports the keys nobody asked about.
    ~ObjectReader();

    bool present() const { return object_ != nullptr; }
    bool has(const char* key);
    std::string pointer(const char* key) const { return pointer_ + "/" + json_pointer_token(key); }
    void error(const char* key, std::string reason) { errors_.push_back({pointer(key), std::move(reason)}); }
    // The raw value (marks the key known); null when absent.
    const nlohmann::json* raw(const char* key);
    void require(const char* key);

    void boolean(const char* key, bool& out);
    void integer(const char* key, int& out, int low, int high);
    // `low`/`high` bound the value; `open_low` excludes low itself.
    void number(const char* key, double& out, double low, double high, bool open_low = false);
    void string(const char* key, std::string& out, bool non_empty = false);
    void vec3(const char* key, std::array<double, 3>& out);
    void matrix(const char* key, math::Mat4& out);
    // `names`: a table of (name, value) pairs, the one definition of an enum's spelling.
    template <class E, class Names>
    void choice(const char* key, E& out, const Names& names) {
        const nlohmann::json* v = raw(key);
        if (!v) return;
        std::string allowed;
        if (v->is_string())
            for (const auto& [name, value] : names)
                if (*v == name) {
                    out = value;
                    return;
                }
        for (const auto& [name, value] : names) allowed += std::string(allowed.empty() ? "" : ", ") + "\"" + name + "\"";
        error(key, "expected one of " + allowed);
    }
    // A sub-object; absent → a reader of defaults; present but not an object → error.
    ObjectReader object(const char* key);
    // Calls `each` with a reader and the pointer of every element of an array of objects.
    void objects(const char* key, const std::function<void(ObjectReader&, std::size_t)>& each);

private:
    const nlohmann::json* object_;
    std::string pointer_;
    ConfigErrors& errors_;
    std::vector<std::string> known_;
};

// Numbers read alone, for arrays and values outside an object.
bool finite_number(const nlohmann::json& v, double& out);
bool numbers(const nlohmann::json& v, std::size_t count, double* out);

}  // namespace hrr::config
