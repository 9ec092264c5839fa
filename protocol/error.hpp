#pragma once
// HRR/1 error codes (PROTOCOL.md §5) and the typed error every layer reports.

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

namespace hrr::protocol {

enum class ErrorCode : std::uint16_t {
    bad_magic = 1,
    unsupported_version = 2,
    bad_sequence = 3,
    payload_too_large = 4,
    malformed_payload = 5,
    value_out_of_range = 6,
    unexpected_message = 7,
    codec_unsupported = 8,
    decode_failed = 9,
    timeout = 10,
    shutting_down = 11,
    authentication_failed = 12,
};

constexpr std::uint16_t first_error_code = 1;
constexpr std::uint16_t last_error_code = 12;

std::string_view to_string(ErrorCode code);
inline std::ostream& operator<<(std::ostream& out, ErrorCode code) {
    return out << static_cast<int>(code) << " (" << to_string(code) << ")";
}

// What went wrong, with the §5 code the peer is told and one line for the log.
struct ProtocolError {
    ErrorCode code;
    std::string text;
};

}  // namespace hrr::protocol
