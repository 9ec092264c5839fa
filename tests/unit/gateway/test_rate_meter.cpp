// Rates over the last 1 s and 10 s from totals sampled at a clock the test owns.
#include <gtest/gtest.h>

#include "gateway/rate_meter.hpp"

using hrr::gateway::RateMeter;
using namespace std::chrono_literals;

TEST(RateMeter, AveragesOverEachWindow) {
    RateMeter m;
    const RateMeter::Clock::time_point t0{};
    EXPECT_EQ(m.per_second(1s), 0.0);
    // 1000 units a second for 9 s, then 5000 a second for 1 s, sampled 10 times a second.
    std::uint64_t total = 0;
    for (int i = 0; i <= 100; ++i) {
        m.sample(t0 + i * 100ms, total);
        total += i < 90 ? 100 : 500;
    }
    EXPECT_NEAR(m.per_second(1s), 5000, 1);
    EXPECT_NEAR(m.per_second(10s), (9 * 1000 + 1 * 5000) / 10.0, 1);
}

TEST(RateMeter, OldSamplesAreLetGo) {
    RateMeter m(10s);
    const RateMeter::Clock::time_point t0{};
    for (int i = 0; i < 1000; ++i) m.sample(t0 + i * 100ms, std::uint64_t(i));
    EXPECT_NEAR(m.per_second(10s), 10, 0.01);  // one unit every 100 ms
    EXPECT_NEAR(m.per_second(60s), 10, 0.2) << "no more than the 10 s it keeps";
}
