#include "protocol/error.hpp"

namespace hrr::protocol {

std::string_view to_string(ErrorCode code) {
    switch (code) {
        case ErrorCode::bad_magic: return "bad magic";
        case ErrorCode::unsupported_version: return "unsupported version";
        case ErrorCode::bad_sequence: return "bad sequence";
        case ErrorCode::payload_too_large: return "payload too large";
        case ErrorCode::malformed_payload: return "malformed payload";
        case ErrorCode::value_out_of_range: return "value out of range";
        case ErrorCode::unexpected_message: return "unexpected message";
        case ErrorCode::codec_unsupported: return "codec unsupported";
        case ErrorCode::decode_failed: return "decode failed";
        case ErrorCode::timeout: return "timeout";
        case ErrorCode::shutting_down: return "shutting down";
        case ErrorCode::authentication_failed: return "authentication failed";
    }
    return "unknown error code";
}

}  // namespace hrr::protocol
