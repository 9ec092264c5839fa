#pragma once
// The stateless rules of PROTOCOL.md §2–§4 for each message: ranges, enum
// values, finiteness, matrix regularity, size consistency. The same function
// guards both directions: the decoder rejects what a peer sent, and the
// encoder refuses to put an invalid message on the wire.
// Rules that need context (HELLO first, tiles inside their frame and view,
// increasing ids) live in session_state.hpp.

#include <optional>
#include <string_view>

#include "protocol/messages.hpp"

namespace hrr::protocol {

std::optional<ProtocolError> validate(const Message& message);
// The same rules for the two messages that carry pixels, without copying them into a Message.
std::optional<ProtocolError> validate(const FrameBegin& message);
std::optional<ProtocolError> validate(const Tile& message);
std::optional<ProtocolError> validate(const ViewSpec& spec);

bool is_valid_utf8(std::string_view text);

// Bytes of a tile after entropy decoding: exact for the fixed-size codecs,
// an upper bound for JPEG and ZFP.
std::uint64_t raw_size_limit(Codec codec, std::uint16_t w, std::uint16_t h);
bool codec_has_fixed_raw_size(Codec codec);

}  // namespace hrr::protocol
