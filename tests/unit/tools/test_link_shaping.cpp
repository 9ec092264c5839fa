// The relay's shaping of one direction, on an injected clock: the delay holds every byte back by
// exactly its time, the rate lets a burst go and then bytes at the rate, the buffer bounds what waits.
#include <gtest/gtest.h>

#include <numeric>

#include "tools/relay/link_shaping.hpp"

using namespace hrr::relay;
using namespace std::chrono_literals;

namespace {
std::vector<std::uint8_t> bytes(std::size_t n) {
    std::vector<std::uint8_t> v(n);
    std::iota(v.begin(), v.end(), std::uint8_t(0));
    return v;
}
}  // namespace

TEST(LinkShaping, EveryByteLeavesItsDelayAfterItCameInAndInOrder) {
    ShapedDirection d(Shaping{50ms, 0, 1 << 20});
    const Clock::time_point t0{};
    d.push(bytes(10), t0);
    d.push(bytes(5), t0 + 20ms);
    EXPECT_EQ(d.next_due(t0), t0 + 50ms);
    EXPECT_TRUE(d.take(t0 + 49ms).empty());
    const auto first = d.take(t0 + 50ms);
    EXPECT_EQ(first, bytes(10)) << "the second chunk is not due yet";
    EXPECT_EQ(d.next_due(t0 + 50ms), t0 + 70ms);
    EXPECT_EQ(d.take(t0 + 70ms), bytes(5));
    EXPECT_FALSE(d.next_due(t0 + 70ms));
    EXPECT_EQ(d.buffered(), 0u);
}

TEST(LinkShaping, TheRateLetsABurstThenBytesAtTheRate) {
    ShapedDirection d(Shaping{0ms, 10000, 1 << 20});  // 10 kB/s
    const Clock::time_point t0{};
    d.push(bytes(200000), t0);
    std::size_t sent = d.take(t0, 1 << 20).size();
    EXPECT_EQ(sent, 64u * 1024) << "the bucket's burst";
    EXPECT_TRUE(d.take(t0).empty());
    const auto due = d.next_due(t0);
    ASSERT_TRUE(due);
    EXPECT_GT(*due, t0);
    EXPECT_LE(*due, t0 + 1ms) << "a byte's worth of time";
    sent += d.take(t0 + 2s, 1 << 20).size();
    EXPECT_NEAR(double(sent), 64 * 1024 + 20000, 1.0);
    sent += d.take(t0 + 2s + 500ms, 1 << 20).size();
    EXPECT_NEAR(double(sent), 64 * 1024 + 25000, 1.0);
}

TEST(LinkShaping, AFullBufferStopsTheReading) {
    ShapedDirection d(Shaping{10ms, 0, 100});
    const Clock::time_point t0{};
    d.push(bytes(60), t0);
    EXPECT_TRUE(d.has_room());
    EXPECT_EQ(d.room(), 40u);
    d.push(bytes(40), t0);
    EXPECT_FALSE(d.has_room());
    EXPECT_EQ(d.room(), 0u);
    EXPECT_EQ(d.take(t0 + 10ms, 30).size(), 30u);
    EXPECT_EQ(d.room(), 30u) << "room again as bytes leave";
}
