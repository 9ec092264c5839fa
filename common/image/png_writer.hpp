#pragma once
// PNG snapshots for people: colour as it is, depth mapped so a person can
// read it (near bright, far dark, background a flat colour).

#include <cstdint>
#include <filesystem>
#include <vector>

#include "common/image/image.hpp"

namespace hrr {

// The image as PNG bytes (zlib_level 1 is fast, 9 small). Throws std::runtime_error if libpng fails.
std::vector<std::uint8_t> encode_png(ImageView<const Rgba8> rgba, int zlib_level = 6);
// Throws std::runtime_error when the file cannot be written.
void write_png(const std::filesystem::path& path, ImageView<const Rgba8> rgba);
// Depth shown over the range its surface pixels actually use, background in blue-grey.
void write_depth_png(const std::filesystem::path& path, ImageView<const float> depth, float far_value);

}  // namespace hrr
