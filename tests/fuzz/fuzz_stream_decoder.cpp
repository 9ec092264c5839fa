// libFuzzer target: arbitrary bytes, cut into arbitrary chunks, through the
// stream decoder and both roles' state machines. Every message that decodes
// must re-encode to a message that decodes to itself, so the fuzzer also
// hunts for encoder/decoder disagreements, not only for crashes.
#include <cstdint>
#include <cstdlib>
#include <span>

#include "protocol/message_codec.hpp"
#include "protocol/session_state.hpp"
#include "protocol/stream_decoder.hpp"

using namespace hrr::protocol;

namespace {

void check_round_trip(const Message& message) {
    std::vector<std::uint8_t> bytes;
    if (encode_message(message, 0, bytes)) std::abort();  // decoded, so it was valid: it must encode
    StreamDecoder again;
    std::span<const std::uint8_t> input(bytes);
    auto step = again.decode(input);
    const auto* decoded = std::get_if<Message>(&step);
    if (!decoded || !input.empty()) std::abort();
    // Compare bytes, not values: NaN-free by validation, but -0.0 == 0.0 would hide a sign flip.
    std::vector<std::uint8_t> bytes_again;
    if (encode_message(*decoded, 0, bytes_again) || bytes_again != bytes) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    // The first byte picks the chunk size, so that every split point gets explored.
    const std::size_t chunk = 1 + data[0] % 64;
    std::span<const std::uint8_t> rest(data + 1, size - 1);
    StreamDecoder decoder(1u << 20);
    SessionState as_server(Role::server);
    SessionState as_client(Role::client);
    as_server.on_send(Hello{Role::server, 1, 1, all_codecs_mask, default_max_payload, "fuzz"});
    as_client.on_send(Hello{Role::client, 1, 1, all_codecs_mask, default_max_payload, "fuzz"});
    // The client has allowed every flag and sent requests up to a large id,
    // so that frames in the input reach the deeper frame and tile rules.
    CodecSettings everything;
    everything.tile_flags_allowed = tile_flag::all;
    as_client.on_send(everything);
    ViewSpec view;
    view.width = view.height = 64;
    as_client.on_send(ViewRequest{UINT64_MAX / 2, 0, -1, {view}});
    bool server_ok = true, client_ok = true;
    while (!rest.empty()) {
        auto piece = rest.first(std::min(chunk, rest.size()));
        rest = rest.subspan(piece.size());
        while (true) {
            auto step = decoder.decode(piece);
            if (auto* message = std::get_if<Message>(&step)) {
                check_round_trip(*message);
                if (server_ok) server_ok = !as_server.on_receive(*message);
                if (client_ok) client_ok = !as_client.on_receive(*message);
                continue;
            }
            if (std::holds_alternative<ProtocolError>(step)) return 0;
            if (piece.empty()) break;
        }
    }
    return 0;
}
