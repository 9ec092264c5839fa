#pragma once
// The HRR/1 wire layout: message header and every payload, field by field
// (PROTOCOL.md §2–§3). Pure functions over byte buffers; no I/O.

#include <cstdint>
#include <span>
#include <vector>

#include "protocol/messages.hpp"
#include "protocol/result.hpp"

namespace hrr::protocol {

struct Header {
    std::uint8_t type = 0;  // raw: a receiver must be able to skip unknown types
    std::uint16_t flags = 0;
    std::uint32_t payload_size = 0;
    std::uint32_t sequence = 0;
};

void write_header(const Header& header, std::span<std::uint8_t, header_size> out);

// Parses and checks magic and version only: the size limit and sequence are
// the receiver's to judge (StreamDecoder).
Result<Header> parse_header(std::span<const std::uint8_t, header_size> in);

// Validates, then appends the payload bytes of a message.
std::optional<ProtocolError> encode_payload(const Message& message, std::vector<std::uint8_t>& out);
// The same for a FRAME_BEGIN, which is not copied into a Message first.
std::optional<ProtocolError> encode_payload(const FrameBegin& message, std::vector<std::uint8_t>& out);

// Validates, then appends header + payload.
std::optional<ProtocolError> encode_message(const Message& message, std::uint32_t sequence,
                                            std::vector<std::uint8_t>& out);

// A TILE's fixed part, the 32 bytes before its data (PROTOCOL.md §4), for a transport that carries the
// data apart from it (the cluster's MPI): the pixels are then never copied to be framed.
constexpr std::size_t tile_fixed_size = 32;
struct TileFixedPart {
    Tile tile;  // its data empty
    std::uint32_t data_size = 0;
};
// Validates the whole tile, then appends its fixed part.
std::optional<ProtocolError> encode_tile_fixed(const Tile& tile, std::vector<std::uint8_t>& out);
// Exactly tile_fixed_size bytes, every field in range.
Result<TileFixedPart> decode_tile_fixed(std::span<const std::uint8_t> bytes);
// The tile with its data in place, under every rule decode_payload applies to a TILE.
Result<Tile> with_data(TileFixedPart&& part, TileBytes&& data);

// Parses a payload of a known type exactly (no short or trailing bytes), then validates it.
Result<Message> decode_payload(MessageType type, std::span<const std::uint8_t> payload);

}  // namespace hrr::protocol
