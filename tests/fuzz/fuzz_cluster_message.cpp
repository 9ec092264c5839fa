// libFuzzer target: arbitrary bytes as one message between the gateway and a display node (the
// cluster protocol over MPI, protocol/cluster_messages.hpp), as a node or the gateway receives it:
// whole, and as a tile's head followed by its data. Every message that decodes must encode to bytes
// that decode to the same message, so the fuzzer also hunts encoder/decoder disagreements.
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
    // The two-part tile: a head of exactly tile_head_size bytes, the rest as its data.
    if (size >= cluster::tile_head_size) {
        auto head = cluster::decode_tile_head(bytes.first(cluster::tile_head_size));
        if (head.ok()) {
            std::vector<std::uint8_t> tile_data(bytes.begin() + cluster::tile_head_size, bytes.end());
            auto tile = cluster::with_data(std::move(head.value()), std::move(tile_data));
            if (tile.ok()) check_round_trip(cluster::ClusterMessage{std::move(tile.value())});
        }
    }
    return 0;
}
