#pragma once
// Bytes → validated messages, fed in chunks of any size (PROTOCOL.md §2).
// No I/O: the session hands it what the socket read, tests hand it buffers.
// Limits are checked on the header, before a payload byte is stored, so an
// announced 4 GiB payload costs nothing but ERROR 4; below the limit the
// buffer grows with the bytes that actually arrive.

#include <cstdint>
#include <span>
#include <variant>
#include <vector>

#include "protocol/message_codec.hpp"

namespace hrr::protocol {

struct NeedMoreBytes {};
struct SkippedUnknown {
    std::uint8_t type;
    std::uint32_t payload_size;
};
using DecodeStep = std::variant<NeedMoreBytes, Message, SkippedUnknown, ProtocolError>;

// Only HELLO or ERROR may open a conversation, and neither can be larger
// than this: a session passes it as the first message's limit, so a peer that
// has not yet said who it is cannot make us store more.
constexpr std::uint32_t largest_opening_payload = 1 + 1 + 2 + 2 + 4 + 4 + 2 + max_string_bytes;

class StreamDecoder {
public:
    explicit StreamDecoder(std::uint32_t max_payload = default_max_payload, std::uint32_t first_message_limit = UINT32_MAX)
        : max_payload_(max_payload), first_message_limit_(first_message_limit) {}

    // Consumes bytes from the front of `input` up to the end of the next
    // message and returns it; NeedMoreBytes once `input` is used up. After an
    // error the stream is beyond repair: every later call returns that error.
    DecodeStep decode(std::span<const std::uint8_t>& input);

    std::uint64_t messages_decoded() const { return messages_; }
    std::uint64_t unknown_skipped() const { return unknown_; }
    std::uint64_t bytes_consumed() const { return bytes_; }
    std::uint32_t max_payload() const { return max_payload_; }

private:
    DecodeStep fail(ProtocolError error);
    DecodeStep on_header();

    // What the payload buffer keeps between messages; a larger one is given back.
    static constexpr std::size_t retained_capacity = 4u << 20;

    std::uint32_t max_payload_;
    std::uint32_t first_message_limit_;  // for the payload of the first known message
    std::uint32_t expected_sequence_ = 0;
    std::uint8_t header_bytes_[header_size] = {};
    std::size_t header_filled_ = 0;
    bool in_payload_ = false;
    bool skipping_ = false;
    Header header_;
    std::vector<std::uint8_t> payload_;
    std::size_t payload_filled_ = 0;
    std::optional<ProtocolError> failed_;
    std::uint64_t messages_ = 0;
    std::uint64_t unknown_ = 0;
    std::uint64_t bytes_ = 0;
};

}  // namespace hrr::protocol
