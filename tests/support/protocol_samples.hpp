#pragma once
// Messages shared by the protocol tests: the values behind the golden hex
// files, and helpers to read those files and to build valid conversations.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::test {

// A ViewSpec whose matrices are exact in binary (1.5, -1.25, -2.25, 1.75).
protocol::ViewSpec golden_view_spec();

struct GoldenCase {
    std::string file;  // under tests/data/golden/
    std::uint32_t sequence;
    protocol::Message message;
};
std::vector<GoldenCase> golden_cases();
// gtest prints a parameter with this instead of dumping its bytes.
inline void PrintTo(const GoldenCase& c, std::ostream* out) { *out << c.file; }

// Bytes of a hex file: pairs of hex digits, whitespace ignored, '#' to end of line a comment.
std::vector<std::uint8_t> read_hex_file(const std::filesystem::path& path);
std::filesystem::path test_data_dir();

// OpenGL's window depth (glDepthRange 0..1, NDC z in [-1, 1]) of eye-space distance z for a
// standard perspective projection: the reference every ray-cast depth is checked against.
double gl_window_depth(double z, double near, double far);

protocol::ViewSpec simple_view(std::uint16_t id, std::uint16_t width, std::uint16_t height);
protocol::FrameBegin frame_for(std::uint64_t frame_id, std::uint64_t request_id, const protocol::ViewSpec& view,
                               std::uint16_t tiles_x, std::uint16_t tiles_y);
protocol::Tile raw_color_tile(std::uint64_t frame_id, std::uint16_t view_id, std::uint16_t x, std::uint16_t y,
                              std::uint16_t w, std::uint16_t h);

std::vector<std::uint8_t> encode(const protocol::Message& m, std::uint32_t sequence);

}  // namespace hrr::test
