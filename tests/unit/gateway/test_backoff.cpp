// Reconnect waits: doubling from the first to the cap, jittered within the upper half, reset by a link.
#include <gtest/gtest.h>

#include "gateway/backoff.hpp"

using hrr::gateway::Backoff;
using namespace std::chrono_literals;

TEST(Backoff, DoublesToItsCapWithJitterInTheUpperHalf) {
    Backoff b(250ms, 10000ms, 42);
    std::chrono::milliseconds ceiling = 250ms;
    for (int attempt = 0; attempt < 12; ++attempt) {
        const auto wait = b.next();
        EXPECT_GE(wait, ceiling / 2) << attempt;
        EXPECT_LE(wait, ceiling) << attempt;
        ceiling = std::min(ceiling * 2, std::chrono::milliseconds(10000));
    }
    b.reset();
    EXPECT_LE(b.next(), 250ms);
}

TEST(Backoff, TwoGatewaysDoNotDialInStep) {
    Backoff a(1000ms, 10000ms, 1), b(1000ms, 10000ms, 2);
    int same = 0;
    for (int i = 0; i < 10; ++i) same += a.next() == b.next();
    EXPECT_LT(same, 3);
}
