// libFuzzer target: arbitrary bytes as one message between the gateway and a display node (the
// cluster protocol over MPI, protocol/cluster_messages.hpp), as a node or the gateway receives it:
// whole, and in place, as a node receives it into a tile's bytes. Every message that decodes must encode to bytes
// that decode to the same message, so the fuzzer also hunts encoder/decoder disagreements.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "protocol/cluster_messages.hpp"

using namespace hrr::protocol;

namespace {

void check_round_trip(const cluster::ClusterMessage& message) {
    const std::vector<std::uint8_t> bytes = cluster::encode(message);
    const auto again = cluster::decode(bytes);
    if (!again.ok() || cluster::encode(again.value()) != bytes) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> bytes(data, size);
    if (const auto message = cluster::decode(bytes); message.ok()) check_round_trip(message.value());
    // As a node receives it: into a tile's bytes, a tile's head into the room before its data.
    if (auto received = cluster::receive_in_place(size)) {
        std::copy(bytes.begin(), bytes.end(), received->message.begin());
        if (const auto message = cluster::decode_in_place(std::move(*received)); message.ok()) check_round_trip(message.value());
    }
    return 0;
}
