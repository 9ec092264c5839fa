#include "common/config/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hrr::config {

using nlohmann::json;

std::string json_pointer_token(const std::string& key) {
    std::string out;
    for (char c : key) {
        if (c == '~') out += "~0";
        else if (c == '/') out += "~1";
        else out += c;
    }
    return out;
}

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = up;
        }
    }
    return row[b.size()];
}

std::string shorten(const json& v) {
    std::string text = v.dump();
    return text.size() > 40 ? text.substr(0, 37) + "..." : text;
}

std::string range_text(double low, double high, bool open_low) {
    std::ostringstream s;
    s << (open_low ? "(" : "[") << low << ", " << high << "]";
    return s.str();
}
}  // namespace

std::optional<std::string> nearest_name(const std::string& key, const std::vector<std::string>& known) {
    std::optional<std::string> best;
    std::size_t best_distance = std::max<std::size_t>(2, key.size() / 3) + 1;
    for (const auto& name : known) {
        const std::size_t d = edit_distance(key, name);
        if (d < best_distance) {
            best_distance = d;
            best = name;
        }
    }
    return best;
}

bool finite_number(const json& v, double& out) {
    if (!v.is_number()) return false;
    out = v.get<double>();
    return std::isfinite(out);
}

bool numbers(const json& v, std::size_t count, double* out) {
    if (!v.is_array() || v.size() != count) return false;
    for (std::size_t i = 0; i < count; ++i)
        if (!finite_number(v[i], out[i])) return false;
    return true;
}

ObjectReader::ObjectReader(const json* object, std::string pointer, ConfigErrors& errors)
    : object_(object), pointer_(std::move(pointer)), errors_(errors) {}

ObjectReader::~ObjectReader() {
    if (!object_ || !object_->is_object()) return;
    for (const auto& [key, value] : object_->items()) {
        if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
        std::string reason = "unknown key";
        if (const auto near = nearest_name(key, known_)) reason += "; did you mean '" + *near + "'?";
        errors_.push_back({pointer_ + "/" + json_pointer_token(key), reason});
    }
}

const json* ObjectReader::raw(const char* key) {
    known_.emplace_back(key);
    if (!object_ || !object_->is_object()) return nullptr;
    const auto it = object_->find(key);
    return it == object_->end() ? nullptr : &*it;
}

bool ObjectReader::has(const char* key) {
    return raw(key) != nullptr;
}

void ObjectReader::require(const char* key) {
    if (object_ && object_->is_object() && !object_->contains(key)) error(key, "required");
}

void ObjectReader::boolean(const char* key, bool& out) {
    const json* v = raw(key);
    if (!v) return;
    if (!v->is_boolean()) return error(key, "expected true or false, not " + shorten(*v));
    out = v->get<bool>();
}

void ObjectReader::integer(const char* key, int& out, int low, int high) {
    const json* v = raw(key);
    if (!v) return;
    const std::string expected = "expected an integer in " + std::to_string(low) + ".." + std::to_string(high);
    if (!v->is_number_integer()) return error(key, expected + ", not " + shorten(*v));
    const auto n = v->get<long long>();
    if (n < low || n > high) return error(key, expected + ", not " + std::to_string(n));
    out = static_cast<int>(n);
}

void ObjectReader::number(const char* key, double& out, double low, double high, bool open_low) {
    const json* v = raw(key);
    if (!v) return;
    double d = 0;
    const std::string expected = "expected a finite number in " + range_text(low, high, open_low);
    if (!finite_number(*v, d)) return error(key, expected + ", not " + shorten(*v));
    if (d < low || d > high || (open_low && d == low)) return error(key, expected + ", not " + shorten(*v));
    out = d;
}

void ObjectReader::string(const char* key, std::string& out, bool non_empty) {
    const json* v = raw(key);
    if (!v) return;
    if (!v->is_string()) return error(key, "expected a string, not " + shorten(*v));
    if (non_empty && v->get<std::string>().empty()) return error(key, "must not be empty");
    out = v->get<std::string>();
}

void ObjectReader::vec3(const char* key, std::array<double, 3>& out) {
    const json* v = raw(key);
    if (!v) return;
    std::array<double, 3> read{};
    if (!numbers(*v, 3, read.data())) return error(key, "expected an array of 3 finite numbers");
    out = read;
}

void ObjectReader::matrix(const char* key, math::Mat4& out) {
    const json* v = raw(key);
    if (!v) return;
    math::Mat4 read{};
    if (!numbers(*v, 16, read.data())) return error(key, "expected an array of 16 finite numbers (column-major)");
    out = read;
}

ObjectReader ObjectReader::object(const char* key) {
    const json* v = raw(key);
    if (v && !v->is_object()) {
        error(key, "expected an object, not " + shorten(*v));
        return ObjectReader(nullptr, pointer(key), errors_);
    }
    return ObjectReader(v, pointer(key), errors_);
}

void ObjectReader::objects(const char* key, const std::function<void(ObjectReader&, std::size_t)>& each) {
    const json* v = raw(key);
    if (!v) return;
    if (!v->is_array()) return error(key, "expected an array, not " + shorten(*v));
    for (std::size_t i = 0; i < v->size(); ++i) {
        const std::string where = pointer(key) + "/" + std::to_string(i);
        if (!(*v)[i].is_object()) {
            errors_.push_back({where, "expected an object, not " + shorten((*v)[i])});
            continue;
        }
        ObjectReader element(&(*v)[i], where, errors_);
        each(element, i);
    }
}

}  // namespace hrr::config
