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

// `6df2 D N [id q nbt nct][x y z][r0 … r8][b …][c …]…`: D (flysticks defined) is ignored.
bool parse_6df2(std::string_view rest, std::vector<DtrackFlystick>& sticks, std::string* why) {
    LineReader r(rest);
    long long defined = 0, count = 0;
    if (!r.integer(defined) || !r.integer(count) || count < 0 || count > 1000) return fail(why, "6df2: flystick counts missing or out of range");
    for (long long i = 0; i < count; ++i) {
        const std::string which = "6df2: flystick " + std::to_string(i) + ": ";
        DtrackFlystick f;
        double head[4];
        double position[3];
        if (!r.group(head, 4)) return fail(why, which + "[id quality nbt nct] expected");
        if (head[0] < 0 || head[0] != std::floor(head[0]) || head[0] > 1e6) return fail(why, which + "id is not a non-negative integer");
        if (head[2] < 0 || head[2] > 128 || head[2] != std::floor(head[2])) return fail(why, which + "more than 128 buttons, or not a count");
        if (head[3] < 0 || head[3] > 16 || head[3] != std::floor(head[3])) return fail(why, which + "more than 16 controllers, or not a count");
        if (!r.group(position, 3)) return fail(why, which + "[x y z] expected");
        if (!r.group(f.body.rotation.data(), 9)) return fail(why, which + "[9 rotation numbers] expected");
        f.body.id = int(head[0]);
        f.body.quality = head[1];
        f.body.position_mm = {position[0], position[1], position[2]};
        f.button_count = int(head[2]);
        std::array<double, 4> words{};
        const std::size_t word_count = std::size_t(f.button_count + 31) / 32;
        if (!r.group(words.data(), word_count)) return fail(why, which + "[" + std::to_string(word_count) + " button words] expected");
        for (std::size_t k = 0; k < word_count; ++k) {
            if (words[k] < 0 || words[k] > 4294967295.0 || words[k] != std::floor(words[k])) return fail(why, which + "a button word is not a u32");
            f.buttons.push_back(std::uint32_t(words[k]));
        }
        f.controllers.resize(std::size_t(head[3]));
        if (!r.group(f.controllers.data(), f.controllers.size()))
            return fail(why, which + "[" + std::to_string(f.controllers.size()) + " controllers] expected");
        for (double c : f.controllers)
            if (c < -1.0 || c > 1.0) return fail(why, which + "a controller is outside [-1, 1]");
        sticks.push_back(std::move(f));
    }
    if (!r.at_end()) return fail(why, "6df2: more on the line than its flysticks");
    return true;
}

}  // namespace

std::optional<DtrackFrame> parse_dtrack(std::string_view datagram, std::string* why) {
    DtrackFrame frame;
    bool seen_6d = false, seen_6df2 = false;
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
        } else if (keyword == "6df2") {
            if (seen_6df2) {
                fail(why, "two 6df2 lines in one datagram");
                return std::nullopt;
            }
            seen_6df2 = true;
            if (!parse_6df2(rest, frame.flysticks, why)) return std::nullopt;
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
