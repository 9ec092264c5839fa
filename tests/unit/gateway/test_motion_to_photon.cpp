// CONFIG.md §5 motion_to_photon_ms without MPI or time: the test says when datagrams arrived, which tick
// carried them and when each node reported its swaps.
#include <gtest/gtest.h>

#include "gateway/motion_to_photon.hpp"

using namespace hrr::gateway;
using namespace std::chrono_literals;

namespace {
const MotionToPhoton::Clock::time_point t0 = MotionToPhoton::Clock::time_point{} + 1h;
}

TEST(MotionToPhoton, ASampleEndsAtTheLastNodesSwapOfItsTickOrALaterOne) {
    MotionToPhoton motion({1, 2});
    EXPECT_FALSE(motion.figures().p50) << "no sample yet";
    const MotionToPhoton::Clock::time_point arrivals[] = {t0, t0 + 4ms};
    motion.ticked(7, arrivals);
    motion.swapped(1, 7, t0 + 20ms);
    EXPECT_EQ(motion.figures().samples, 0u) << "node 2 has not swapped it yet";
    motion.swapped(2, 6, t0 + 22ms);
    EXPECT_EQ(motion.figures().samples, 0u) << "an older tick does not carry the datagrams";
    motion.swapped(2, 9, t0 + 40ms);  // it was sent only the newest tick: 9 carries 7's motion too
    const auto f = motion.figures();
    ASSERT_EQ(f.samples, 2u);
    ASSERT_TRUE(f.p50 && f.p99);
    EXPECT_DOUBLE_EQ(*f.p99, 40.0);
    EXPECT_DOUBLE_EQ(*f.p50, 40.0) << "of {36, 40}, the upper";
    EXPECT_DOUBLE_EQ(f.sum_ms, 76.0);
    motion.swapped(1, 5, t0 + 50ms);
    motion.swapped(3, 100, t0 + 50ms);  // no such display rank
    EXPECT_EQ(motion.figures().samples, 2u);
}

TEST(MotionToPhoton, PercentilesAreOverTheLastThousandSamples) {
    MotionToPhoton motion({1});
    for (std::uint64_t tick = 1; tick <= 1500; ++tick) {
        const auto arrived = t0 + std::chrono::seconds(tick);
        motion.ticked(tick, std::span(&arrived, 1));
        // The first 500 took a second each; the last thousand 1…1000 ms.
        const auto took = tick <= 500 ? 1000ms : std::chrono::milliseconds(tick - 500);
        motion.swapped(1, tick, arrived + took);
    }
    const auto f = motion.figures();
    EXPECT_EQ(f.samples, 1500u);
    EXPECT_DOUBLE_EQ(*f.p50, 501.0);
    EXPECT_DOUBLE_EQ(*f.p99, 991.0);
}

TEST(MotionToPhoton, ANodeThatNeverSwapsHoldsABoundedNumberOfDatagramsWaiting) {
    MotionToPhoton motion({1, 2});
    for (std::uint64_t tick = 1; tick <= MotionToPhoton::max_waiting + 10; ++tick) {
        const auto arrived = t0 + std::chrono::microseconds(100 * tick);  // all within max_wait
        motion.ticked(tick, std::span(&arrived, 1));
        motion.swapped(1, tick, arrived + 5ms);
    }
    EXPECT_EQ(motion.figures().abandoned, 10u);
    EXPECT_EQ(motion.figures().samples, 0u);
    motion.swapped(2, MotionToPhoton::max_waiting + 10, t0 + 500ms);
    EXPECT_EQ(motion.figures().samples, MotionToPhoton::max_waiting);
}

TEST(MotionToPhoton, ADatagramWaitingOverASecondIsLetGoAndAStoppedNodeIsNotWaitedFor) {
    MotionToPhoton motion({1, 2});
    const MotionToPhoton::Clock::time_point first[] = {t0};
    motion.ticked(1, first);
    motion.swapped(1, 1, t0 + 1500ms);  // node 2 never swaps it
    EXPECT_EQ(motion.figures().abandoned, 1u);
    EXPECT_EQ(motion.figures().samples, 0u);
    motion.node_done(2);
    const MotionToPhoton::Clock::time_point second[] = {t0 + 2s};
    motion.ticked(2, second);
    motion.swapped(1, 2, t0 + 2s + 20ms);
    ASSERT_EQ(motion.figures().samples, 1u) << "node 2 stopped: node 1's swap ends the sample";
    EXPECT_DOUBLE_EQ(*motion.figures().p50, 20.0);
}

TEST(MotionToPhoton, WithoutDisplayRanksNothingIsKept) {
    MotionToPhoton motion({});
    const MotionToPhoton::Clock::time_point arrived[] = {t0};
    motion.ticked(1, arrived);
    motion.swapped(1, 1, t0 + 1ms);
    EXPECT_EQ(motion.figures().samples, 0u);
    EXPECT_EQ(motion.figures().abandoned, 0u);
}
