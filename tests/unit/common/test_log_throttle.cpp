// A storm's journal lines: the first at once, then one per interval with the
// count of those held back meanwhile.
#include <gtest/gtest.h>

#include "common/cli/log_throttle.hpp"

using namespace hrr;
using namespace std::chrono_literals;

TEST(LogThrottle, OneLineAnIntervalWithTheCountHeldBack) {
    LogThrottle throttle(1s);
    const auto t0 = LogThrottle::Clock::time_point{} + 100s;
    EXPECT_EQ(throttle.admit(t0), 0u) << "the first is logged at once";
    for (int i = 1; i <= 99; ++i) EXPECT_FALSE(throttle.admit(t0 + i * 10ms)) << i;  // 100 in a second
    EXPECT_EQ(throttle.admit(t0 + 1s), 99u) << "the next line says how many were not";
    EXPECT_FALSE(throttle.admit(t0 + 1500ms));
    EXPECT_EQ(throttle.admit(t0 + 5s), 1u);
    EXPECT_EQ(throttle.admit(t0 + 7s), 0u) << "a quiet spell: nothing held back";
}
