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

// Validates, then appends header + payload.
std::optional<ProtocolError> encode_message(const Message& message, std::uint32_t sequence,
                                            std::vector<std::uint8_t>& out);

// Parses a payload of a known type exactly (no short or trailing bytes), then validates it.
Result<Message> decode_payload(MessageType type, std::span<const std::uint8_t> payload);

}  // namespace hrr::protocol
