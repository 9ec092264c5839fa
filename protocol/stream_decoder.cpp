#include "protocol/stream_decoder.hpp"

#include <algorithm>
#include <cstring>
#include <string>

namespace hrr::protocol {

DecodeStep StreamDecoder::fail(ProtocolError error) {
    failed_ = error;
    return error;
}

DecodeStep StreamDecoder::on_header() {
    auto parsed = parse_header(std::span<const std::uint8_t, header_size>(header_bytes_, header_size));
    if (!parsed) return fail(parsed.error());
    header_ = parsed.value();
    if (header_.payload_size > max_payload_)
        return fail({ErrorCode::payload_too_large, "payload of " + std::to_string(header_.payload_size) +
                                                       " bytes exceeds max_payload " + std::to_string(max_payload_)});
    if (header_.sequence != expected_sequence_)
        return fail({ErrorCode::bad_sequence, "sequence " + std::to_string(header_.sequence) + ", expected " +
                                                  std::to_string(expected_sequence_)});
    ++expected_sequence_;
    skipping_ = !is_known_type(header_.type);
    if (!skipping_ && messages_ == 0 && header_.payload_size > first_message_limit_)
        return fail({ErrorCode::payload_too_large, "a first message of " + std::to_string(header_.payload_size) +
                                                       " bytes, over the " + std::to_string(first_message_limit_) +
                                                       " that can open a conversation"});
    // The payload grows as its bytes arrive: a peer that announces 64 MiB and
    // sends 16 bytes costs 16 bytes, not the announcement.
    payload_.clear();
    if (payload_.capacity() > retained_capacity) payload_.shrink_to_fit();
    payload_filled_ = 0;
    in_payload_ = true;
    return NeedMoreBytes{};
}

DecodeStep StreamDecoder::decode(std::span<const std::uint8_t>& input) {
    if (failed_) return *failed_;
    while (true) {
        if (!in_payload_) {
            const std::size_t take = std::min(input.size(), header_size - header_filled_);
            if (take > 0) std::memcpy(header_bytes_ + header_filled_, input.data(), take);
            header_filled_ += take;
            input = input.subspan(take);
            bytes_ += take;
            if (header_filled_ < header_size) return NeedMoreBytes{};
            header_filled_ = 0;
            if (auto step = on_header(); !std::holds_alternative<NeedMoreBytes>(step)) return step;
        }
        const std::size_t take = std::min<std::size_t>(input.size(), header_.payload_size - payload_filled_);
        if (!skipping_ && take > 0) payload_.insert(payload_.end(), input.data(), input.data() + take);
        payload_filled_ += take;
        input = input.subspan(take);
        bytes_ += take;
        if (payload_filled_ < header_.payload_size) return NeedMoreBytes{};
        in_payload_ = false;
        if (skipping_) {
            ++unknown_;
            return SkippedUnknown{header_.type, header_.payload_size};
        }
        auto message = decode_payload(static_cast<MessageType>(header_.type), payload_);
        if (!message) return fail(message.error());
        ++messages_;
        return std::move(message.value());
    }
}

}  // namespace hrr::protocol
