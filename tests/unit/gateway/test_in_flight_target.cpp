// remote.requests_in_flight "auto": the bandwidth-delay product in frames and the requests' pace, from
// figures the test gives.
#include <gtest/gtest.h>

#include <limits>

#include "gateway/in_flight_target.hpp"

using hrr::gateway::InFlightTarget;
using namespace std::chrono_literals;

TEST(InFlightTarget, TwoUntilAFrameWasMeasuredAndNoPace) {
    InFlightTarget t;
    t.round_trip(0.2);
    EXPECT_EQ(t.target(), InFlightTarget::at_start);
    EXPECT_EQ(t.spacing(), 0ns);
}

TEST(InFlightTarget, ALongRoundTripAsksForEnoughToKeepTheServerBusyPacedAtItsRate) {
    // Link b (200 ms RTT) and a server that renders in 35 ms and encodes in 5 while the tiles take 10 ms on
    // the link: (200 + 35 + 10) / 35 = 7.
    InFlightTarget t;
    for (int i = 0; i < 5; ++i) t.frame(0.035, 0.005, 0.010);
    EXPECT_EQ(t.target(), 2) << "no round trip known: (35 + 10) / 35 rounded up";
    t.round_trip(0.2);
    EXPECT_EQ(t.target(), 7);
    EXPECT_NEAR(std::chrono::duration<double>(t.spacing()).count(), 1.1 * 0.035, 1e-9) << "a little over the server's time apart";
}

TEST(InFlightTarget, ARoundTripInflatedByQueuedFramesDoesNotCount) {
    InFlightTarget t;
    for (int i = 0; i < 5; ++i) t.frame(0.035, 0.005, 0.010);
    t.round_trip(0.2);
    t.round_trip(1.4);  // a PONG behind a full buffer
    EXPECT_EQ(t.target(), 7) << "the least round trip since the link came up";
    t.reset();
    t.frame(0.035, 0.005, 0.010);
    t.round_trip(1.4);
    EXPECT_EQ(t.target(), InFlightTarget::most) << "a new link measures anew: (1400 + 45) / 35, bounded";
}

TEST(InFlightTarget, ALinkThatSetsThePaceCountsAsTheSlowestStage) {
    InFlightTarget t;
    for (int i = 0; i < 5; ++i) t.frame(0.010, 0.005, 0.100);  // 100 ms a frame on the link
    t.round_trip(0.2);
    EXPECT_EQ(t.target(), 4) << "(200 + 10 + 100) / 100 rounded up";
    EXPECT_NEAR(std::chrono::duration<double>(t.spacing()).count(), 0.110, 1e-9);
}

TEST(InFlightTarget, ALanNeedsFewAndTheBoundHoldsOnAHugeRoundTrip) {
    InFlightTarget lan;
    for (int i = 0; i < 5; ++i) lan.frame(0.030, 0.0, 0.030);
    lan.round_trip(0.0002);
    EXPECT_EQ(lan.target(), 3) << "(0.2 + 30 + 30) / 30 rounded up";
    InFlightTarget far;
    for (int i = 0; i < 5; ++i) far.frame(0.001, 0.0, 0.0005);
    far.round_trip(2.0);
    EXPECT_EQ(far.target(), InFlightTarget::most);
    InFlightTarget tiny;
    tiny.frame(0, 0, 0);  // a frame of nothing: the stages count as a millisecond each, not as zero
    tiny.round_trip(0);
    EXPECT_EQ(tiny.target(), 1);
    EXPECT_EQ(tiny.spacing(), 1100us);
}

TEST(InFlightTarget, OneSlowFrameDoesNotSwingItAndNonsenseIsIgnored) {
    InFlightTarget t;
    for (int i = 0; i < 9; ++i) t.frame(0.035, 0.005, 0.010);
    t.frame(2.0, 0.005, 3.0);  // one stall
    t.frame(-1, 0.005, 0.01);
    t.frame(0.035, -1, 0.01);
    t.frame(std::numeric_limits<double>::quiet_NaN(), 0.005, 0.01);
    t.frame(0.035, 0.005, std::numeric_limits<double>::infinity());
    t.round_trip(std::numeric_limits<double>::quiet_NaN());
    t.round_trip(-1);
    EXPECT_EQ(t.target(), 2) << "no usable round trip yet";
    t.round_trip(0.2);
    EXPECT_EQ(t.target(), 7) << "the medians of the last frames";
}

TEST(InFlightTarget, EncodingOverlapsRenderingAndTheTransferSoItCountsOnce) {
    // The server encodes one frame while it renders the next, and streams tiles as they are coded: 20 ms to
    // render, 30 to encode, the 30 on the link spent mostly waiting for the encoder.
    InFlightTarget t;
    for (int i = 0; i < 5; ++i) t.frame(0.020, 0.030, 0.030);
    t.round_trip(0.1);
    EXPECT_EQ(t.target(), 5) << "(100 + 20 + 30) / 30: the encoding not counted twice, nor its stage as 50 ms";
    EXPECT_NEAR(std::chrono::duration<double>(t.spacing()).count(), 0.033, 1e-9);
}
