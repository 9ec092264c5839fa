#pragma once
// The byte layout of fuzz_tile_decoder's input, shared by the fuzzer and the
// seed-corpus generator (make_tile_corpus), so that the seeds are what the
// fuzzer reads:
//
//   byte 0      layer (bit 0: 0 colour, 1 depth)
//   byte 1      codec id mod 8 (7 is no codec: the decoders must refuse it)
//   byte 2      entropy id mod 4 (3 is no entropy stage)
//   byte 3, 4   w − 1, h − 1 (tiles of 1..256 pixels a side)
//   byte 5      bit 0: depth convention (0 standard, 1 reversed)
//   bytes 6–9   raw_size, u32 little-endian
//   the rest    the TILE's data
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::fuzz {

struct TileInput {
    protocol::Tile tile;
    protocol::DepthConvention convention = protocol::DepthConvention::standard;
};

constexpr std::size_t tile_input_header_bytes = 10;

inline std::optional<TileInput> parse_tile_input(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < tile_input_header_bytes) return std::nullopt;
    TileInput in;
    protocol::Tile& t = in.tile;
    t.layer = (bytes[0] & 1) ? protocol::Layer::depth : protocol::Layer::color;
    t.codec = static_cast<protocol::Codec>(bytes[1] % 8);
    t.entropy = static_cast<protocol::Entropy>(bytes[2] % 4);
    t.w = static_cast<std::uint16_t>(bytes[3] + 1);
    t.h = static_cast<std::uint16_t>(bytes[4] + 1);
    in.convention = (bytes[5] & 1) ? protocol::DepthConvention::reversed : protocol::DepthConvention::standard;
    t.raw_size = std::uint32_t(bytes[6]) | std::uint32_t(bytes[7]) << 8 | std::uint32_t(bytes[8]) << 16 | std::uint32_t(bytes[9]) << 24;
    t.data.assign(bytes.begin() + tile_input_header_bytes, bytes.end());
    return in;
}

// The inverse, for the generator: w and h must be in 1..256.
inline std::vector<std::uint8_t> to_tile_input(const protocol::Tile& t, protocol::DepthConvention convention) {
    std::vector<std::uint8_t> out = {
        std::uint8_t(t.layer == protocol::Layer::depth),
        std::uint8_t(t.codec),
        std::uint8_t(t.entropy),
        std::uint8_t(t.w - 1),
        std::uint8_t(t.h - 1),
        std::uint8_t(convention == protocol::DepthConvention::reversed),
        std::uint8_t(t.raw_size),
        std::uint8_t(t.raw_size >> 8),
        std::uint8_t(t.raw_size >> 16),
        std::uint8_t(t.raw_size >> 24),
    };
    out.insert(out.end(), t.data.begin(), t.data.end());
    return out;
}

}  // namespace hrr::fuzz
