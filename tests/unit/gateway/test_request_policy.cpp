// When view requests go out, driven by a clock the test owns: in-flight
// limits, settling, timeouts, a static scene that costs nothing, reconnects.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "gateway/request_policy.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace hrr::views;
using namespace std::chrono_literals;
using Clock = RequestPolicy::Clock;

namespace {
HeadPose at_position(double x, double yaw_deg = 0) {
    return {math::multiply(math::translation(x, 1.7, 0), math::rotation_about({0, 0, 0}, {0, 1, 0}, yaw_deg))};
}
const Clock::time_point t0{};
}  // namespace

TEST(RequestPolicy, AtMostTheLimitInFlightAndAFrameSettlesEveryEarlierRequest) {
    RequestPolicy p({.requests_in_flight = 2, .timeout = 5000ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    ASSERT_TRUE(p.should_request(at_position(0), 0, t0));
    EXPECT_EQ(p.sent(at_position(0), 0, t0), 1u);
    ASSERT_TRUE(p.should_request(at_position(0.01), 0, t0 + 10ms));
    EXPECT_EQ(p.sent(at_position(0.01), 0, t0 + 10ms), 2u);
    EXPECT_FALSE(p.should_request(at_position(0.02), 0, t0 + 20ms)) << "two in flight";
    const auto latency = p.frame_complete(2, t0 + 110ms);
    ASSERT_TRUE(latency);
    EXPECT_EQ(*latency, 100ms);
    EXPECT_EQ(p.in_flight(), 0u) << "frame 2 settled request 1 too";
    EXPECT_EQ(p.spoiled(), 1u);
    EXPECT_FALSE(p.frame_complete(1, t0 + 120ms)) << "already settled";
}

TEST(RequestPolicy, AStaticSceneSendsNothingMoreUntilSomethingChanges) {
    RequestPolicy p({.requests_in_flight = 2, .timeout = 5000ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    p.sent(at_position(0), 7, t0);
    p.frame_complete(1, t0 + 50ms);
    EXPECT_FALSE(p.should_request(at_position(0.0005), 7, t0 + 1s)) << "moved less than min_move";
    EXPECT_FALSE(p.should_request(at_position(0, 0.05), 7, t0 + 1s)) << "turned less than min_turn";
    EXPECT_TRUE(p.should_request(at_position(0.002), 7, t0 + 1s)) << "moved 2 mm";
    EXPECT_TRUE(p.should_request(at_position(0, 0.2), 7, t0 + 1s)) << "turned 0.2°";
    EXPECT_TRUE(p.should_request(at_position(0), 8, t0 + 1s)) << "settings, timestep or layout changed";
    EXPECT_FALSE(p.should_request(at_position(0), 7, t0 + 1h)) << "nothing changed, however long";
}

TEST(RequestPolicy, ANewestRequestUnsettledPastTheTimeoutIsSentAgainUnderANewId) {
    RequestPolicy p({.requests_in_flight = 1, .timeout = 500ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    p.sent(at_position(0), 0, t0);
    EXPECT_FALSE(p.should_request(at_position(0), 0, t0 + 499ms));
    EXPECT_TRUE(p.should_request(at_position(0), 0, t0 + 501ms)) << "even with nothing changed and the limit reached";
    EXPECT_EQ(p.sent(at_position(0), 0, t0 + 501ms), 2u);
    EXPECT_EQ(p.timed_out(), 1u);
    EXPECT_EQ(p.in_flight(), 1u);
    EXPECT_TRUE(p.frame_complete(2, t0 + 600ms));
}

TEST(RequestPolicy, AfterALinkResetTheFirstRequestGoesOutWhateverChanged) {
    RequestPolicy p({.requests_in_flight = 2, .timeout = 5000ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    p.sent(at_position(0), 0, t0);
    p.sent(at_position(0.5), 0, t0);
    p.link_reset();
    EXPECT_EQ(p.in_flight(), 0u);
    EXPECT_TRUE(p.should_request(at_position(0.5), 0, t0 + 1s));
    EXPECT_EQ(p.sent(at_position(0.5), 0, t0 + 1s), 3u) << "ids never restart";
}

TEST(RequestPolicy, AFrameThatReachedNoNodeIsAskedForAgainThoughNothingChanged) {
    RequestPolicy p({.requests_in_flight = 2, .timeout = 5000ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    p.sent(at_position(0), 3, t0);
    p.frame_complete(1, t0 + 50ms);
    EXPECT_FALSE(p.should_request(at_position(0), 3, t0 + 1s));
    p.request_again();
    EXPECT_TRUE(p.should_request(at_position(0), 3, t0 + 1s));
    EXPECT_EQ(p.sent(at_position(0), 3, t0 + 1s), 2u);
    EXPECT_FALSE(p.should_request(at_position(0), 3, t0 + 1100ms)) << "once, not at every tick";
}

namespace {
// Ticks every 16 ms from 0 to 160 ms with a head that moves at each: when requests went out (ms).
std::vector<int> sent_at_ticks(RequestPolicy& p) {
    std::vector<int> sent_at;
    for (int t = 0; t <= 160; t += 16)
        if (p.should_request(at_position(t * 0.001), 0, t0 + std::chrono::milliseconds(t))) {
            p.sent(at_position(t * 0.001), 0, t0 + std::chrono::milliseconds(t));
            sent_at.push_back(t);
        }
    return sent_at;
}
}  // namespace

TEST(RequestPolicy, PacedRequestsKeepTheirSpacingOnAverageWhateverTheTicks) {
    RequestPolicy p({.requests_in_flight = 16, .timeout = 5000ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    p.pace(40ms);
    // Ticks every 16 ms with a head that moves at each: sent at 0, 48 (due 40), 80 (due 80), 128 (due 120), 160.
    const std::vector<int> sent_at = sent_at_ticks(p);
    EXPECT_EQ(sent_at, (std::vector<int>{0, 48, 80, 128, 160})) << "on schedule: due a spacing after the last due time";
    // A pause: the next is due a spacing after it was sent, not at once again and again.
    ASSERT_TRUE(p.should_request(at_position(1), 0, t0 + 1000ms));
    p.sent(at_position(1), 0, t0 + 1000ms);
    EXPECT_FALSE(p.should_request(at_position(2), 0, t0 + 1030ms));
    EXPECT_TRUE(p.should_request(at_position(2), 0, t0 + 1040ms));
    p.link_reset();
    EXPECT_TRUE(p.should_request(at_position(3), 0, t0 + 1041ms)) << "a new link asks at once";
}

TEST(RequestPolicy, ASpacingJustOverATickIsKeptNotRoundedUpToTwoTicks) {
    RequestPolicy p({.requests_in_flight = 16, .timeout = 5000ms, .min_move_m = 0.001, .min_turn_deg = 0.1});
    p.pace(20ms);
    const std::vector<int> sent_at = sent_at_ticks(p);
    EXPECT_EQ(sent_at, (std::vector<int>{0, 32, 48, 64, 80, 112, 128, 144, 160})) << "8 gaps in 160 ms: 20 ms on average, not 32";
}
