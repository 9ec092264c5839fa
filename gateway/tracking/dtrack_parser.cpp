#include "gateway/tracking/dtrack_parser.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

namespace hrr::gateway::tracking {

namespace {

// Reads numbers and bracketed groups off one line, with no allocation.
class LineReader {
public:
    explicit LineReader(std::string_view line) : rest_(line) {}
    bool number(double& out) {
        skip_space();
        const char* begin = rest_.data();
        const auto [end, ec] = std::from_chars(begin, begin + rest_.size(), out);
        if (ec != std::errc() || !std::isfinite(out)) return false;
        rest_.remove_prefix(std::size_t(end - begin));
        return true;
    }
    bool integer(long long& out) {
        skip_space();
        const char* begin = rest_.data();
        const auto [end, ec] = std::from_chars(begin, begin + rest_.size(), out);
        if (ec != std::errc()) return false;
        rest_.remove_prefix(std::size_t(end - begin));
        return true;
    }
    bool expect(char c) {
        skip_space();
        if (rest_.empty() || rest_.front() != c) return false;
        rest_.remove_prefix(1);
        return true;
    }
    bool at_end() {
        skip_space();
        return rest_.empty();
    }
    // `[a b c …]` with exactly `count` numbers.
    bool group(double* out, std::size_t count) {
        if (!expect('[')) return false;
        for (std::size_t i = 0; i < count; ++i)
            if (!number(out[i])) return false;
        return expect(']');
    }

private:
    void skip_space() {
        while (!rest_.empty() && std::isspace(static_cast<unsigned char>(rest_.front()))) rest_.remove_prefix(1);
    }
    std::string_view rest_;
};

bool fail(std::string* why, const std::string& text) {
    if (why) *why = text;
    return false;
}

bool parse_6d(std::string_view rest, std::vector<DtrackBody>& bodies, std::string* why) {
    LineReader r(rest);
    long long count = 0;
    if (!r.integer(count) || count < 0 || count > 1000) return fail(why, "6d: body count missing or out of range");
    for (long long i = 0; i < count; ++i) {
        DtrackBody b;
        double id_and_quality[2];
        double six[6];
        if (!r.group(id_and_quality, 2)) return fail(why, "6d: body " + std::to_string(i) + ": [id quality] expected");
        if (!r.group(six, 6)) return fail(why, "6d: body " + std::to_string(i) + ": [x y z eta theta phi] expected");
        if (!r.group(b.rotation.data(), 9)) return fail(why, "6d: body " + std::to_string(i) + ": [9 rotation numbers] expected");
        if (id_and_quality[0] < 0 || id_and_quality[0] != std::floor(id_and_quality[0]) || id_and_quality[0] > 1e6)
            return fail(why, "6d: body id is not a non-negative integer");
        b.id = int(id_and_quality[0]);
        b.quality = id_and_quality[1];
        b.position_mm = {six[0], six[1], six[2]};
        bodies.push_back(b);
    }
    if (!r.at_end()) return fail(why, "6d: more on the line than its bodies");
    return true;
}

}  // namespace

std::optional<DtrackFrame> parse_dtrack(std::string_view datagram, std::string* why) {
    DtrackFrame frame;
    bool seen_6d = false;
    while (!datagram.empty()) {
        const auto newline = datagram.find_first_of("\r\n");
        std::string_view line = datagram.substr(0, newline);
        datagram.remove_prefix(newline == std::string_view::npos ? datagram.size() : newline + 1);
        const auto space = line.find(' ');
        const std::string_view keyword = line.substr(0, space);
        const std::string_view rest = space == std::string_view::npos ? std::string_view() : line.substr(space + 1);
        if (keyword == "6d") {
            if (seen_6d) {
                fail(why, "two 6d lines in one datagram");
                return std::nullopt;
            }
            seen_6d = true;
            if (!parse_6d(rest, frame.bodies, why)) return std::nullopt;
        } else if (keyword == "fr") {
            LineReader r(rest);
            long long counter = 0;
            if (!r.integer(counter) || !r.at_end()) {
                fail(why, "fr: not a frame counter");
                return std::nullopt;
            }
            frame.frame_counter = counter;
        }
        // ts, 6dcal, 3d, 6df, gl, … carry nothing we use.
    }
    return frame;
}

}  // namespace hrr::gateway::tracking
