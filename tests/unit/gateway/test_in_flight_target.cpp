// remote.requests_in_flight "auto": the bandwidth-delay product in frames, from figures the test gives.
#include <gtest/gtest.h>

#include <limits>

#include "gateway/in_flight_target.hpp"

using hrr::gateway::InFlightTarget;

TEST(InFlightTarget, TwoUntilAFrameWasMeasured) {
    InFlightTarget t;
    EXPECT_EQ(t.target(0.2), InFlightTarget::at_start);
}

TEST(InFlightTarget, ALongRoundTripAsksForEnoughToKeepTheServerBusy) {
    // Link b (200 ms RTT) and a server that takes 35 ms a frame, 10 ms on the link: (200 + 35 + 10) / 35 = 7.
    InFlightTarget t;
    for (int i = 0; i < 5; ++i) t.frame(0.035, 0.010);
    EXPECT_EQ(t.target(0.2), 7);
    EXPECT_EQ(t.target(std::nullopt), 2) << "no round trip known: (35 + 10) / 35 rounded up";
}

TEST(InFlightTarget, ALinkThatSetsThePaceCountsAsTheSlowestStage) {
    InFlightTarget t;
    for (int i = 0; i < 5; ++i) t.frame(0.010, 0.100);  // 100 ms a frame on the link
    EXPECT_EQ(t.target(0.2), 4) << "(200 + 10 + 100) / 100 rounded up";
}

TEST(InFlightTarget, ALanNeedsOneOrTwoAndTheBoundHoldsOnAHugeRoundTrip) {
    InFlightTarget lan;
    for (int i = 0; i < 5; ++i) lan.frame(0.030, 0.030);
    EXPECT_EQ(lan.target(0.0002), 3) << "(0.2 + 30 + 30) / 30 rounded up";
    InFlightTarget far;
    for (int i = 0; i < 5; ++i) far.frame(0.001, 0.0005);
    EXPECT_EQ(far.target(2.0), InFlightTarget::most);
    InFlightTarget tiny;
    tiny.frame(0, 0);  // a frame of nothing: the stages count as a millisecond each, not as zero
    EXPECT_EQ(tiny.target(0.0), 1);
}

TEST(InFlightTarget, OneSlowFrameDoesNotSwingItAndNonsenseIsIgnored) {
    InFlightTarget t;
    for (int i = 0; i < 9; ++i) t.frame(0.035, 0.010);
    t.frame(2.0, 3.0);  // one stall
    t.frame(-1, 0.01);
    t.frame(std::numeric_limits<double>::quiet_NaN(), 0.01);
    t.frame(0.035, std::numeric_limits<double>::infinity());
    EXPECT_EQ(t.target(0.2), 7) << "the medians of the last frames";
    EXPECT_EQ(t.target(std::numeric_limits<double>::quiet_NaN()), 2) << "an unusable round trip counts as none";
    t.reset();
    EXPECT_EQ(t.target(0.2), InFlightTarget::at_start);
}
