// Gateway ↔ node messages: every kind round-trips, and a node refuses bytes
// that are short, long, of an unknown kind, or wrap an invalid HRR/1 message.
#include <gtest/gtest.h>

#include "protocol/cluster_messages.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::protocol;
using namespace hrr::protocol::cluster;
using namespace hrr::test;

namespace {
std::vector<ClusterMessage> one_of_each() {
    PoseTick tick{42, 123456789, hrr::math::identity(), tick_flag::link_up};
    tick.head[12] = 0.5;
    return {FrameViews{7, frame_for(3, 2, simple_view(1, 64, 32), 1, 1)},
            FrameTile{7, raw_color_tile(3, 1, 0, 0, 16, 8)},
            FrameMark{7, 12},
            tick,
            Stop{},
            NodeStats{2, 59.9, 1000, 77, 3, 4.5, 0.01}};
}
}  // namespace

TEST(ClusterMessages, EveryKindRoundTrips) {
    for (const ClusterMessage& m : one_of_each()) {
        const auto bytes = encode(m);
        auto back = decode(bytes);
        ASSERT_TRUE(back) << back.error().text;
        EXPECT_EQ(encode(back.value()), bytes) << "kind " << int(bytes[0]);
        EXPECT_EQ(back.value().index(), m.index());
    }
    const auto tile = decode(encode(FrameTile{7, raw_color_tile(3, 1, 0, 0, 16, 8)}));
    EXPECT_EQ(std::get<FrameTile>(tile.value()).tile.data.size(), 16u * 8 * 4);
}

TEST(ClusterMessages, ShortLongUnknownAndInvalidBytesAreRefused) {
    for (const ClusterMessage& m : one_of_each()) {
        auto bytes = encode(m);
        auto longer = bytes;
        longer.push_back(0);
        EXPECT_FALSE(decode(longer)) << "kind " << int(bytes[0]) << " with a byte too many";
        if (bytes.size() > 1) {
            bytes.pop_back();
            EXPECT_FALSE(decode(bytes)) << "kind " << int(bytes[0]) << " a byte short";
        }
    }
    EXPECT_FALSE(decode(std::vector<std::uint8_t>{}));
    EXPECT_FALSE(decode(std::vector<std::uint8_t>{99}));
    // A wrapped TILE whose own fields are invalid (w = 0) is refused by HRR/1's rules.
    auto bytes = encode(FrameTile{7, raw_color_tile(3, 1, 0, 0, 16, 8)});
    const std::size_t w_offset = 1 + 8 + 4 + 8 + 2 + 6 + 4;  // kind, frame, size; TILE: frame_id, view_id, 6 u8s, x, y
    bytes[w_offset] = bytes[w_offset + 1] = 0;
    const auto refused = decode(bytes);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::value_out_of_range);
    PoseTick bad;
    bad.head[0] = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(decode(encode(bad)));
}
