// The gateway's tick without a link or a timer: a clock the test owns drives the pose ticks, the
// requests planned from the running config, the 5 s request timeout (remote.timeout_ms) in no time,
// the nodes' intake holding requests back, a new plan asked for though the head stood still, and
// timesteps played at scene.play_fps.
#include <gtest/gtest.h>

#include "gateway/request_loop.hpp"
#include "tests/support/cave_config.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace std::chrono_literals;
namespace tick_flag = protocol::cluster::tick_flag;

namespace {

struct GatewayTick : ::testing::Test {
    config::ClusterConfig config = test::valid_config(test::cave_json());
    ManualClock clock;
    RequestLoop loop{config, clock.now()};
    FrameSink::Intake open{true, 0};

    RequestLoop::Tick tick(bool link_up = true, FrameSink::Intake intake = {true, 0}) { return loop.tick(clock.now(), link_up, intake); }
};

}  // namespace

TEST_F(GatewayTick, TheFirstTickAsksForEveryScreensViewAndNumbersItsTick) {
    const auto first = tick();
    EXPECT_EQ(first.pose.tick, 1u);
    EXPECT_TRUE(first.pose.flags & tick_flag::link_up);
    ASSERT_TRUE(first.request);
    EXPECT_EQ(first.request->request_id, 1u);
    EXPECT_EQ(first.request->views.size(), 5u);  // front, left, right (stereo: two), floor
    EXPECT_EQ(first.request->client_time_ns, first.pose.sent_ns);
    clock.advance(10ms);
    const auto second = tick();
    EXPECT_EQ(second.pose.tick, 2u);
    EXPECT_FALSE(second.request) << "a still head asks for nothing more";
}

TEST_F(GatewayTick, WithTheLinkDownTicksGoOnAndNothingIsAsked) {
    const auto t = tick(false);
    EXPECT_FALSE(t.pose.flags & tick_flag::link_up);
    EXPECT_FALSE(t.request);
    EXPECT_EQ(loop.counters().requested, 0u);
}

TEST_F(GatewayTick, AnUnansweredRequestIsAskedAgainAfterTheTimeoutUnderANewId) {
    ASSERT_TRUE(tick().request);
    clock.advance(4999ms);
    EXPECT_FALSE(tick().request);
    clock.advance(2ms);  // 5 s: remote.timeout_ms
    const auto again = tick();
    ASSERT_TRUE(again.request);
    EXPECT_EQ(again.request->request_id, 2u);
    EXPECT_EQ(loop.counters().timed_out, 1u);
    clock.advance(40ms);
    const auto latency = loop.frame_complete(2, clock.now());
    ASSERT_TRUE(latency);
    EXPECT_EQ(*latency, 40ms);
}

TEST_F(GatewayTick, ARequestTheNodesCouldNotTakeIsHeldAndCountedUntilTheyCan) {
    EXPECT_FALSE(tick(true, {false, 0}).request);
    EXPECT_FALSE(tick(true, {false, 0}).request);
    EXPECT_EQ(loop.counters().held_back, 2u);
    EXPECT_TRUE(tick(true, {true, 0}).request);
    ASSERT_TRUE(loop.frame_complete(1, clock.now()));
    EXPECT_FALSE(tick(true, {true, 0}).request);
    EXPECT_TRUE(tick(true, {true, 1}).request) << "a frame went to no node: what it showed is asked for again";
}

TEST_F(GatewayTick, ANewPlanIsAskedForThoughTheHeadStoodStill) {
    ASSERT_TRUE(tick().request);
    ASSERT_TRUE(loop.frame_complete(1, clock.now()));
    EXPECT_FALSE(tick().request);
    config::ClusterConfig cube = config;
    cube.views.layout = config::Layout::cubemap6;
    loop.replan(cube);
    const auto t = tick();
    ASSERT_TRUE(t.request);
    EXPECT_EQ(t.request->views.size(), 6u);
    EXPECT_EQ(loop.shape_of(t.request->request_id).layout, config::Layout::cubemap6);
    EXPECT_EQ(loop.shape_of(1).layout, config::Layout::screens) << "a frame is routed by the layout its request was planned with";
}

TEST_F(GatewayTick, TimestepsPlayAtPlayFpsEachAskedForOnce) {
    config::ClusterConfig playing = config;
    playing.scene.play_fps = 2;
    playing.scene.timestep = 0;
    loop.replan(playing);
    loop.animation_info(3);
    const auto first = tick();
    ASSERT_TRUE(first.request);
    EXPECT_EQ(first.request->timestep, 0);
    ASSERT_TRUE(loop.frame_complete(first.request->request_id, clock.now()));
    clock.advance(400ms);
    EXPECT_FALSE(tick().request);
    clock.advance(100ms);  // 0.5 s at 2 timesteps a second
    const auto next = tick();
    ASSERT_TRUE(next.request);
    EXPECT_EQ(next.request->timestep, 1);
    ASSERT_TRUE(loop.frame_complete(next.request->request_id, clock.now()));
    clock.advance(1000ms);  // two more: 3 wraps to 0
    const auto wrapped = tick();
    ASSERT_TRUE(wrapped.request);
    EXPECT_EQ(wrapped.request->timestep, 0);
}

TEST(GatewayNavigation, TheJoystickFliesTheSceneAtEveryTickAndAsksForTheModelItMade) {
    auto j = test::cave_json();
    // Full forward for 10 s, the wand pointing along -z; the scene 2 m further off, scaled to millimetres.
    j["interaction"] = {{"script", {{"steps", {{{"for_s", 10}, {"axes", {0, 1}}}}}}}};
    j["scene"] = {{"to_room", {0.001, 0, 0, 0, 0, 0.001, 0, 0, 0, 0, 0.001, 0, 0, 0, -2, 1}}};
    const config::ClusterConfig c = test::valid_config(j);
    ManualClock clock;
    RequestLoop loop(c, clock.now());
    const FrameSink::Intake open{true, 0};
    const auto first = loop.tick(clock.now(), true, open);
    ASSERT_TRUE(first.request);
    EXPECT_TRUE(first.pose.flags & tick_flag::wand_tracked);
    EXPECT_EQ(first.pose.model, c.scene.to_room) << "no time has passed at the first tick: N is the identity";
    ASSERT_TRUE(loop.frame_complete(first.request->request_id, clock.now()));
    clock.advance(100ms);
    const auto second = loop.tick(clock.now(), true, open);
    // The viewer flew 0.1 m along -z: the scene came 0.1 m nearer, and the nodes draw it so at once.
    EXPECT_NEAR(second.pose.model[14], -1.9, 1e-12) << "the tick carries N · scene.to_room";
    ASSERT_TRUE(second.request) << "the head stood still, but the eye moved relative to the scene";
    const math::Mat4 model = second.request->views.front().model;
    EXPECT_NEAR(model[0], 0.001, 1e-15);
    EXPECT_NEAR(model[14], -1.9, 1e-12) << "N · scene.to_room";
    EXPECT_EQ(second.request->views.front().view, first.request->views.front().view) << "the views stay the screens'";
    ASSERT_TRUE(loop.frame_complete(second.request->request_id, clock.now()));
    clock.advance(5s);
    const auto long_tick = loop.tick(clock.now(), true, open);
    EXPECT_NEAR(long_tick.pose.model[14], -1.8, 1e-12) << "a tick counts at most 0.1 s";
    loop.reset_navigation();
    clock.advance(10ms);
    EXPECT_NEAR(loop.tick(clock.now(), true, open).pose.model[14], -1.99, 1e-12) << "from the identity again";
    config::ClusterConfig moved = c;
    moved.scene.to_room = math::identity();
    loop.replan(moved);
    clock.advance(10ms);
    const auto moved_tick = loop.tick(clock.now(), true, open);
    EXPECT_NEAR(moved_tick.pose.model[14], 0.01, 1e-12) << "a new scene.to_room resets N, and the nodes hear of it with the tick";
    EXPECT_NEAR(moved_tick.pose.model[0], 1.0, 1e-12);
}

TEST_F(GatewayTick, AStillSceneIsRefreshedOnceLosslesslyAtScaleOne) {
    config::ClusterConfig scaled = config;
    scaled.views.scale = 0.5;
    loop.replan(scaled);
    const auto first = tick();
    ASSERT_TRUE(first.request);
    EXPECT_EQ(first.request->views.front().width, 880) << "800 and views.guard_band's 40 a side";
    EXPECT_FALSE(first.codecs_first);
    ASSERT_TRUE(loop.frame_complete(first.request->request_id, clock.now()));
    clock.advance(499ms);
    EXPECT_FALSE(tick().request) << "still for less than after_ms";
    clock.advance(1ms);
    const auto refresh = tick();
    ASSERT_TRUE(refresh.request) << "still for after_ms: the views once more";
    EXPECT_EQ(refresh.request->views.front().width, 1760) << "at scale 1, with its guard band";
    ASSERT_TRUE(refresh.codecs_first);
    EXPECT_EQ(refresh.codecs_first->color_codec, protocol::Codec::rgba8);
    EXPECT_EQ(refresh.codecs_first->color_entropy, protocol::Entropy::lz4);
    EXPECT_EQ(refresh.codecs_first->depth_codec, protocol::Codec::f32);
    EXPECT_EQ(refresh.codecs_first->tile_flags_allowed & protocol::tile_flag::unchanged, 0) << "no UNCHANGED across the codec change";
    EXPECT_TRUE(refresh.codecs_first->tile_flags_allowed & protocol::tile_flag::background);
    EXPECT_TRUE(loop.refresh().is_refresh(refresh.request->request_id));
    EXPECT_EQ(loop.shape_of(refresh.request->request_id).scale, 1.0);
    ASSERT_TRUE(loop.frame_complete(refresh.request->request_id, clock.now()));
    clock.advance(2s);
    EXPECT_FALSE(tick().request) << "once per still period";
    EXPECT_EQ(loop.refresh().figures().count, 1u);
    loop.ask_again();  // something changed
    const auto changed = tick();
    EXPECT_TRUE(changed.codecs_back) << "the running codecs come back first";
    ASSERT_TRUE(changed.request);
    EXPECT_EQ(changed.request->views.front().width, 880);
    EXPECT_FALSE(changed.codecs_first);
}

TEST_F(GatewayTick, ARefreshTheLinkCouldNotBringWithinMaxSIsSkippedAndCounted) {
    const auto first = tick();
    ASSERT_TRUE(first.request);
    ASSERT_TRUE(loop.frame_complete(first.request->request_id, clock.now()));
    // 1 MB/s measured: five 1760² views (1600² screens and their guard bands) of raw RGBA and depth (124 MB) take far more than max_s 1.
    loop.refresh().frame_measured(1'000'000, 1.0);
    clock.advance(600ms);
    EXPECT_FALSE(tick().request);
    EXPECT_EQ(loop.refresh().figures().skipped, 1u);
    EXPECT_NEAR(loop.refresh().figures().estimate_s, 5 * 1760.0 * 1760 * 8 / 1e6, 1e-6) << "1600² and views.guard_band's 80 a side";
    clock.advance(1s);
    tick();
    EXPECT_EQ(loop.refresh().figures().skipped, 1u) << "once per still period";
    config::ClusterConfig never = config;
    never.views.refresh.reset();
    loop.replan(never);
    ASSERT_TRUE(tick().request);  // the replan is a change
    clock.advance(5s);
    EXPECT_FALSE(tick().request) << "views.refresh: false";
}

TEST_F(GatewayTick, NextAndPreviousStepFromTheTimestepTheRemoteShows) {
    loop.animation_info(5, 3);  // scene.timestep -1: the remote's current, 3
    auto asked = [&] {
        clock.advance(10ms);
        const auto t = tick();
        if (t.request) {
            EXPECT_TRUE(loop.frame_complete(t.request->request_id, clock.now()));  // answered at once
        }
        return t.request ? t.request->timestep : -2;
    };
    EXPECT_EQ(asked(), -1);
    loop.step_timesteps(1);
    EXPECT_EQ(asked(), 4);
    loop.step_timesteps(1);
    EXPECT_EQ(asked(), 0) << "after the last, the first";
    loop.step_timesteps(-1);
    EXPECT_EQ(asked(), 4) << "before the first, the last";
}

TEST(GatewayMotion, ATickThatMovedTheHeadOrTheSceneCarriesTheArrivalsOfTheDatagramsThatMovedIt) {
    auto j = test::cave_json();
    j["tracking"] = {{"source", "json"}, {"bind", "127.0.0.1"}, {"port", 5000}, {"head", {0, 1.2, 0.3}}};
    const config::ClusterConfig c = test::valid_config(j);
    ManualClock clock;
    RequestLoop loop(c, clock.now());
    const FrameSink::Intake open{true, 0};
    const std::string at_x = R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.1,1.2,0.3,1]})";
    loop.tick(clock.now(), true, open);
    const auto arrived = clock.now() + 2ms;
    clock.advance(2ms);
    ASSERT_TRUE(loop.on_tracking_datagram(at_x, "127.0.0.1", clock.now(), nullptr));
    clock.advance(1ms);
    EXPECT_FALSE(loop.on_tracking_datagram(R"({"head": [1, 2, "x"]})", "127.0.0.1", clock.now(), nullptr));
    clock.advance(13ms);
    const auto moved = loop.tick(clock.now(), true, open);
    ASSERT_EQ(moved.moved_by.size(), 1u) << "the datagram that moved the head, not the one dropped";
    EXPECT_EQ(moved.moved_by.front(), arrived);
    clock.advance(16ms);
    EXPECT_TRUE(loop.tick(clock.now(), true, open).moved_by.empty()) << "no datagram since";
    ASSERT_TRUE(loop.on_tracking_datagram(at_x, "127.0.0.1", clock.now(), nullptr));
    clock.advance(16ms);
    EXPECT_TRUE(loop.tick(clock.now(), true, open).moved_by.empty()) << "the same pose again moved nothing";
    // The joystick pushed forward: the head stays, N moves the scene.
    const std::string flying = R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.1,1.2,0.3,1],
        "wand": {"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.2,1.0,0,1], "buttons": 0, "axes": [0, 1]}})";
    const auto pushed = clock.now();
    ASSERT_TRUE(loop.on_tracking_datagram(flying, "127.0.0.1", clock.now(), nullptr));
    clock.advance(16ms);
    const auto flown = loop.tick(clock.now(), true, open);
    ASSERT_EQ(flown.moved_by.size(), 1u) << "N moved";
    EXPECT_EQ(flown.moved_by.front(), pushed);
    EXPECT_NE(flown.pose.model, c.scene.to_room);
    // The joystick let go, then only the wand moved: its ray is drawn anew, that is motion too.
    ASSERT_TRUE(loop.on_tracking_datagram(R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.1,1.2,0.3,1],
        "wand": {"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.2,1.0,0,1], "buttons": 0, "axes": [0, 0]}})", "127.0.0.1", clock.now(), nullptr));
    clock.advance(16ms);
    loop.tick(clock.now(), true, open);
    const auto pointed = clock.now();
    ASSERT_TRUE(loop.on_tracking_datagram(R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.1,1.2,0.3,1],
        "wand": {"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.25,1.0,0,1], "buttons": 0, "axes": [0, 0]}})", "127.0.0.1", clock.now(), nullptr));
    clock.advance(16ms);
    const auto waved = loop.tick(clock.now(), true, open);
    ASSERT_EQ(waved.moved_by.size(), 1u) << "the wand's ray moved";
    EXPECT_EQ(waved.moved_by.front(), pointed);
}

namespace {
// Ticks at 60 Hz with the scripted head orbiting (every tick has news); the requests that went out.
int requests_over(RequestLoop& loop, ManualClock& clock, int ticks) {
    int sent = 0;
    for (int i = 0; i < ticks; ++i) {
        clock.advance(16ms);
        if (loop.tick(clock.now(), true, {true, 0}).request) ++sent;
    }
    return sent;
}
}  // namespace

TEST(GatewayInFlight, AutoKeepsTwoInFlightUntilFramesTellTheRoundTripThenCoversIt) {
    auto j = test::cave_json();
    j["tracking"] = {{"source", "scripted"}};
    ASSERT_FALSE(j["remote"].contains("requests_in_flight")) << "the default is CONFIG.md's \"auto\"";
    const config::ClusterConfig c = test::valid_config(j);
    ManualClock clock;
    RequestLoop loop(c, clock.now());
    EXPECT_EQ(requests_over(loop, clock, 10), 2) << "two until a frame was measured";
    EXPECT_EQ(loop.counters().in_flight_limit, 2);
    // Frame 2 (settling 1 too): 35 ms to render, 5 to encode, 10 ms on a link whose round trip is 200 ms.
    loop.frame_measured(0.035, 0.005, 0.010, 0.2);
    ASSERT_TRUE(loop.frame_complete(2, clock.now()));
    EXPECT_EQ(loop.counters().in_flight_limit, 7);
    EXPECT_EQ(requests_over(loop, clock, 6), 3) << "paced 38.5 ms apart (1.1 x the server's 35 ms): ticks 16 ms apart send at 0, 48, 80 ms";
    EXPECT_EQ(requests_over(loop, clock, 40), 4) << "the round trip covered: 7 in flight";
    EXPECT_EQ(loop.counters().in_flight, 7u);
    loop.link_up();  // a new link: measured anew
    EXPECT_EQ(loop.counters().in_flight_limit, 2);
    EXPECT_EQ(loop.counters().in_flight, 0u);
}

TEST(GatewayInFlight, AFixedNumberStaysWhateverTheFramesTellAndIsNotPaced) {
    auto j = test::cave_json();
    j["tracking"] = {{"source", "scripted"}};
    j["remote"]["requests_in_flight"] = 16;
    const config::ClusterConfig c = test::valid_config(j);
    ManualClock clock;
    RequestLoop loop(c, clock.now());
    loop.frame_measured(0.035, 0.005, 0.010, 0.2);  // would be 7, paced 38.5 ms apart, with "auto"
    EXPECT_EQ(requests_over(loop, clock, 10), 10) << "one a tick: no pacing";
    EXPECT_EQ(loop.counters().in_flight_limit, 16);
}
