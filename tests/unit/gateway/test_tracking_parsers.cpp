// Tracking datagrams parsed with no sockets: DTrack ASCII frames as ART's
// trackers send them, JSON poses, and everything that must be dropped.
#include <gtest/gtest.h>

#include <cmath>

#include "common/math/camera.hpp"
#include "gateway/tracking/dtrack_parser.hpp"
#include "gateway/tracking/json_pose_parser.hpp"
#include "gateway/tracking/pose_check.hpp"

using namespace hrr;
using namespace hrr::gateway::tracking;

namespace {
// A DTrack2 frame with two 6d bodies, the second untracked (quality −1), in the shape of ART's manual;
// the first body turned 30° about (1, 2, 3), written with DTrack's 6 decimals.
const char* sample =
    "fr 21753\r\n"
    "ts 39596.024831\r\n"
    "6dcal 2\r\n"
    "6d 2 [0 1.000][326.848 -187.216 109.474 -160.1011 -2.1843 -27.1034]"
    "[0.875595 0.420031 -0.238552 -0.381753 0.904304 0.191048 0.295970 -0.076213 0.952152] "
    "[1 -1.000][0.000 0.000 0.000 0.0000 0.0000 0.0000][0 0 0 0 0 0 0 0 0]\r\n"
    "3d 1 [2 1.000][10.0 20.0 30.0]\r\n";
}  // namespace

TEST(Dtrack, ASampleFrameGivesItsBodies) {
    std::string why;
    const auto frame = parse_dtrack(sample, &why);
    ASSERT_TRUE(frame) << why;
    EXPECT_EQ(frame->frame_counter, 21753);
    ASSERT_EQ(frame->bodies.size(), 2u);
    EXPECT_EQ(frame->bodies[0].id, 0);
    EXPECT_DOUBLE_EQ(frame->bodies[0].quality, 1.0);
    EXPECT_DOUBLE_EQ(frame->bodies[0].position_mm[1], -187.216);
    EXPECT_DOUBLE_EQ(frame->bodies[0].rotation[1], 0.420031) << "r1: second row of the first column";
    EXPECT_LT(frame->bodies[1].quality, 0) << "untracked";
}

TEST(Dtrack, BadDatagramsAreRefusedWithAReason) {
    for (const char* bad : {"6d 1 [0 1.0][1 2 3 4 5 6][1 0 0 0 1 0 0 0]",         // 8 rotation numbers
                            "6d 2 [0 1.0][1 2 3 4 5 6][1 0 0 0 1 0 0 0 1]",      // fewer bodies than announced
                            "6d 1 [0 1.0][1 2 nan 4 5 6][1 0 0 0 1 0 0 0 1]",    // not a number
                            "6d 1 [0 1.0][1 2 1e999 4 5 6][1 0 0 0 1 0 0 0 1]",  // not finite
                            "6d 1 [-3 1.0][1 2 3 4 5 6][1 0 0 0 1 0 0 0 1]",     // negative id
                            "6d x", "fr twelve", "6d 1 [0 1.0][1 2 3 4 5 6][1 0 0 0 1 0 0 0 1] junk"}) {
        std::string why;
        EXPECT_FALSE(parse_dtrack(bad, &why)) << bad;
        EXPECT_FALSE(why.empty()) << bad;
    }
    EXPECT_TRUE(parse_dtrack("fr 1\nts 2.0\n")) << "a frame without 6d bodies is valid: nothing tracked";
}

TEST(PoseCheck, AProperRotationInMillimetresBecomesARigidPoseInMetres) {
    const auto frame = parse_dtrack(sample);
    ASSERT_TRUE(frame);
    const DtrackBody& b = frame->bodies[0];
    std::string why;
    const auto pose = checked_pose(b.rotation, {b.position_mm[0] / 1000, b.position_mm[1] / 1000, b.position_mm[2] / 1000}, &why);
    ASSERT_TRUE(pose) << why;
    EXPECT_NEAR(math::at(*pose, 0, 3), 0.326848, 1e-12);
    EXPECT_NEAR(math::at(*pose, 1, 0), 0.420031, 1e-12);
    // tracker_to_room: the tracker's origin 2 m up.
    const auto room = to_room(math::translation(0, 2, 0), *pose);
    EXPECT_NEAR(math::at(room, 1, 3), 2 - 0.187216, 1e-12);
}

TEST(PoseCheck, NonOrthonormalMirroredAndNonFinitePosesAreDropped) {
    std::string why;
    EXPECT_FALSE(checked_pose({1.01, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}, &why)) << "scaled by 1 %";
    EXPECT_NE(why.find("orthonormal"), std::string::npos);
    EXPECT_FALSE(checked_pose({-1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}, &why)) << "a mirror";
    EXPECT_NE(why.find("det"), std::string::npos);
    EXPECT_FALSE(checked_pose({1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, NAN, 0}, &why));
    EXPECT_TRUE(checked_pose({1.0004, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}, &why)) << "within 1e-3";
    EXPECT_FALSE(checked_pose({1, 0, 0, 0, 1, 0, 0, 0, 1}, {600, 0, -900}, &why)) << "1.08 km away";
    EXPECT_NE(why.find("1 km"), std::string::npos) << why;
    EXPECT_TRUE(checked_pose({1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, -999}, &why));
}

TEST(JsonPoses, HeadAndOptionalHand) {
    std::string why;
    const auto poses = parse_json_poses(R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.5,1.7,0,1]})", &why);
    ASSERT_TRUE(poses) << why;
    EXPECT_DOUBLE_EQ(math::at(poses->head, 0, 3), 0.5);
    EXPECT_FALSE(poses->hand);
    const auto both = parse_json_poses(R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "hand": [0,1,0,0, -1,0,0,0, 0,0,1,0, 0.2,1,0,1]})", &why);
    ASSERT_TRUE(both) << why;
    ASSERT_TRUE(both->hand);
    for (const char* bad : {"{}", "[1,2]", "{\"head\": [1,0,0]}", "not json",
                            R"({"head": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})",
                            R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,2]})",
                            R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "hand": "left"})"})
        EXPECT_FALSE(parse_json_poses(bad, &why)) << bad;
}

#include "gateway/tracking/pose_tracker.hpp"

namespace {
config::TrackingConfig tracked(config::TrackingSource source) {
    config::TrackingConfig t;
    t.source = source;
    t.timeout_ms = 500;
    t.tracker_to_room = math::translation(0, 1, 0);
    return t;
}
const std::chrono::steady_clock::time_point start{};
using namespace std::chrono_literals;
}  // namespace

TEST(PoseTracker, DtrackHeadBodyBecomesTheRoomPoseAndBadDatagramsKeepTheLastGoodOne) {
    PoseTracker tracker(tracked(config::TrackingSource::dtrack), config::InteractionConfig{}, start);
    ASSERT_TRUE(tracker.on_datagram("6d 1 [0 1.0][100 700 -200 0 0 0][1 0 0 0 1 0 0 0 1]", "127.0.0.1", start + 10ms));
    EXPECT_NEAR(math::at(tracker.head(start + 10ms).head_to_room, 1, 3), 1.7, 1e-12) << "0.7 m + the tracker's 1 m";
    std::string why;
    EXPECT_FALSE(tracker.on_datagram("6d 1 [0 1.0][100 700 -200 0 0 0][2 0 0 0 1 0 0 0 1]", "127.0.0.1", start + 20ms, &why));
    EXPECT_FALSE(tracker.on_datagram("6d 1 [0 1.0][100 7OO -200 0 0 0][1 0 0 0 1 0 0 0 1]", "127.0.0.1", start + 30ms, &why)) << "letters O for zeros";
    EXPECT_EQ(tracker.counters().dropped, 2u) << "the non-orthonormal one and the one that does not parse";
    EXPECT_NEAR(math::at(tracker.head(start + 40ms).head_to_room, 0, 3), 0.1, 1e-12) << "the last good pose stays";
    // An untracked head (quality −1) is not a bad datagram: the pose goes stale, nothing is dropped.
    EXPECT_FALSE(tracker.on_datagram("6d 1 [0 -1.0][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]", "127.0.0.1", start + 50ms));
    EXPECT_EQ(tracker.counters().dropped, 2u);
    EXPECT_FALSE(tracker.stale(start + 500ms));
    EXPECT_TRUE(tracker.stale(start + 511ms));
    tracker.head(start + 600ms);
    tracker.head(start + 700ms);
    EXPECT_EQ(tracker.counters().stale, 1u) << "counted once per time it went stale";
    EXPECT_EQ(tracker.counters().datagrams, 4u);
}

TEST(PoseTracker, JsonDatagramsAndScriptedPaths) {
    PoseTracker json_tracker(tracked(config::TrackingSource::json), config::InteractionConfig{}, start);
    EXPECT_TRUE(json_tracker.on_datagram(R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.5,0.6,0,1]})", "127.0.0.1", start));
    EXPECT_NEAR(math::at(json_tracker.head(start).head_to_room, 1, 3), 1.6, 1e-12);
    EXPECT_FALSE(json_tracker.on_datagram("{\"head\": 3}", "127.0.0.1", start));
    EXPECT_EQ(json_tracker.counters().dropped, 1u);

    config::TrackingConfig script = tracked(config::TrackingSource::scripted);
    script.head = {0, 1.7, 0};
    script.script_radius_m = 0.3;
    script.script_period_s = 8;
    PoseTracker scripted(script, config::InteractionConfig{}, start);
    EXPECT_NEAR(math::at(scripted.head(start).head_to_room, 0, 3), 0.0, 1e-12) << "starts at tracking.head";
    EXPECT_NEAR(math::at(scripted.head(start + 2s).head_to_room, 0, 3), 0.3, 1e-12) << "a quarter orbit later";
    EXPECT_NEAR(math::at(scripted.head(start + 4s).head_to_room, 2, 3), -0.6, 1e-12) << "half an orbit: across the circle";
    EXPECT_FALSE(scripted.stale(start + 1h)) << "a script never goes stale";
}

// ---- the wand (CONFIG.md §4a) ------------------------------------------------------

TEST(Dtrack, FlysticksGiveTheirButtonsAndControllers) {
    const auto frame = parse_dtrack(
        "fr 7\r\n6df2 3 2 [0 1.000 40 2][200 1200 -300][1 0 0 0 1 0 0 0 1][5 128][0.5 -1.0] [1 -1.000 0 0][0 0 0][0 0 0 0 0 0 0 0 0][][]\r\n");
    ASSERT_TRUE(frame);
    ASSERT_EQ(frame->flysticks.size(), 2u);
    const DtrackFlystick& stick = frame->flysticks[0];
    EXPECT_EQ(stick.body.id, 0);
    EXPECT_TRUE(stick.pressed(0));
    EXPECT_FALSE(stick.pressed(1));
    EXPECT_TRUE(stick.pressed(2));
    EXPECT_TRUE(stick.pressed(39)) << "button 39 is bit 7 of the second word";
    EXPECT_FALSE(stick.pressed(40)) << "beyond nbt";
    EXPECT_EQ(stick.controllers, (std::vector<double>{0.5, -1.0}));
    EXPECT_EQ(frame->flysticks[1].body.quality, -1.0);
    EXPECT_TRUE(frame->flysticks[1].controllers.empty()) << "empty groups are allowed";
}

TEST(Dtrack, BadFlysticksAreRefusedWithAReason) {
    const char* bad[] = {
        "6df2 1 1 [0 1 8 2][0 0 0][1 0 0 0 1 0 0 0 1][1][0.5 1.5]",            // a controller beyond [-1, 1]
        "6df2 1 1 [0 1 129 0][0 0 0][1 0 0 0 1 0 0 0 1][0 0 0 0 0][]",         // more than 128 buttons
        "6df2 1 1 [0 1 8 17][0 0 0][1 0 0 0 1 0 0 0 1][0][]",                  // more than 16 controllers
        "6df2 1 1 [0 1 33 0][0 0 0][1 0 0 0 1 0 0 0 1][1][]",                  // 33 buttons take two words
        "6df2 1 1 [0 1 8 0][0 0 0][1 0 0 0 1 0 0 0 1][4294967296][]",          // a word beyond u32
        "6df2 1 1 [0 1 8 0][0 0 0][1 0 0 0 1 0 0 0 1][1][] trailing",
        "6df2 1 1 [0 1 8 0][0 0 0][1 0 0 0 1 0 0 0 1][1][]\n6df2 1 0",         // two 6df2 lines
    };
    for (const char* datagram : bad) {
        std::string why;
        EXPECT_FALSE(parse_dtrack(datagram, &why)) << datagram;
        EXPECT_NE(why.find("6df2"), std::string::npos) << why;
    }
}

TEST(JsonPoses, TheWandWithItsButtonsAxesAndAnUntrackedPose) {
    const auto poses = parse_json_poses(
        R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": {"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.2,1.2,-0.3,1], "buttons": 5, "axes": [0.25, -1]}})");
    ASSERT_TRUE(poses && poses->wand);
    ASSERT_TRUE(poses->wand->pose);
    EXPECT_EQ((*poses->wand->pose)[13], 1.2);
    EXPECT_EQ(poses->wand->buttons, 5u);
    EXPECT_EQ(poses->wand->axes, (std::array<double, 2>{0.25, -1}));
    const auto untracked = parse_json_poses(R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": {"pose": null, "buttons": 2}})");
    ASSERT_TRUE(untracked && untracked->wand);
    EXPECT_FALSE(untracked->wand->pose);
    for (const char* bad : {R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": {"axes": [0, 1.01]}})",
                            R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": {"buttons": -1}})",
                            R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": {"pose": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})",
                            R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": {"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 1e9,0,0,1]}})",
                            R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1.7,0,1], "wand": 7})"}) {
        std::string why;
        EXPECT_FALSE(parse_json_poses(bad, &why)) << bad;
        EXPECT_NE(why.find("wand"), std::string::npos) << why;
    }
}

TEST(PoseTracker, TheFlystickIsTheWandThroughTrackerToRoomAndItsPointer) {
    config::InteractionConfig interaction;
    interaction.wand_body = 1;
    interaction.wand_to_pointer = math::translation(0, 0, -0.1);  // the tip 10 cm ahead of the tracked body
    PoseTracker tracker(tracked(config::TrackingSource::dtrack), interaction, start);
    EXPECT_FALSE(tracker.wand(start).tracked) << "nothing heard of yet";
    ASSERT_TRUE(tracker.on_datagram(
        "6d 1 [0 1.0][0 700 0 0 0 0][1 0 0 0 1 0 0 0 1]\n6df2 2 2 [0 1 8 2][0 0 0][1 0 0 0 1 0 0 0 1][0][0 0] [1 1 8 2][200 300 -400][1 0 0 0 1 0 0 0 1][6][0.5 1]",
        "127.0.0.1", start + 10ms));
    const views::WandState wand = tracker.wand(start + 10ms);
    EXPECT_TRUE(wand.tracked);
    EXPECT_EQ(wand.buttons, 6u);
    EXPECT_EQ(wand.axes, (std::array<double, 2>{0.5, 1}));
    EXPECT_NEAR(wand.pointer_to_room[12], 0.2, 1e-12);
    EXPECT_NEAR(wand.pointer_to_room[13], 1.3, 1e-12) << "0.3 m + the tracker's 1 m";
    EXPECT_NEAR(wand.pointer_to_room[14], -0.5, 1e-12) << "the pointer's tip 10 cm beyond the body";
    // Quality < 0: untracked, but its buttons and controllers still count; its rotation is not checked.
    ASSERT_TRUE(tracker.on_datagram("6d 1 [0 1.0][0 700 0 0 0 0][1 0 0 0 1 0 0 0 1]\n6df2 2 1 [1 -1 8 2][0 0 0][0 0 0 0 0 0 0 0 0][2][-1 0]",
                                    "127.0.0.1", start + 20ms));
    const views::WandState lost = tracker.wand(start + 20ms);
    EXPECT_FALSE(lost.tracked);
    EXPECT_EQ(lost.buttons, 2u);
    EXPECT_EQ(lost.axes[0], -1.0);
    // A tracked stick with a bad rotation drops the whole datagram: the head's new pose is not used either.
    EXPECT_FALSE(tracker.on_datagram("6d 1 [0 1.0][500 700 0 0 0 0][1 0 0 0 1 0 0 0 1]\n6df2 2 1 [1 1 8 2][0 0 0][2 0 0 0 1 0 0 0 1][0][0 0]",
                                     "127.0.0.1", start + 30ms));
    EXPECT_EQ(tracker.counters().dropped, 1u);
    EXPECT_NEAR(math::at(tracker.head(start + 30ms).head_to_room, 0, 3), 0.0, 1e-12);
    // Heard of no longer than tracking.timeout_ms: untracked and released, so a lost tracker never flies on.
    const views::WandState silent = tracker.wand(start + 521ms);
    EXPECT_FALSE(silent.tracked);
    EXPECT_EQ(silent.buttons, 0u);
    EXPECT_EQ(silent.axes, (std::array<double, 2>{0, 0}));
}

TEST(PoseTracker, OnlyTheAllowedSourcesAreHeard) {
    config::TrackingConfig t = tracked(config::TrackingSource::json);
    t.allowed_sources = {"10.0.0.7", "::1"};
    PoseTracker tracker(t, config::InteractionConfig{}, start);
    const char* datagram = R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.5,0.6,0,1]})";
    std::string why;
    EXPECT_FALSE(tracker.on_datagram(datagram, "10.0.0.8", start, &why));
    EXPECT_NE(why.find("allowed_sources"), std::string::npos) << why;
    EXPECT_TRUE(tracker.on_datagram(datagram, "::ffff:10.0.0.7", start)) << "the IPv4-mapped form of an allowed address";
    EXPECT_TRUE(tracker.on_datagram(datagram, "0:0::1", start));
    EXPECT_EQ(tracker.counters().dropped, 1u);
    EXPECT_EQ(tracker.counters().foreign, 1u);
    EXPECT_EQ(tracker.counters().datagrams, 3u);
}

TEST(PoseTracker, AScriptedWandStepsThroughItsScript) {
    config::InteractionConfig interaction;
    interaction.script = {config::WandScriptStep{2, {0, 1}, 0, {0, 1.2, -0.3}, 0, 0},
                          config::WandScriptStep{1, {1, 0}, 1u << 4, {0.5, 1.0, -0.5}, 90, 0}};
    PoseTracker tracker(tracked(config::TrackingSource::fixed), interaction, start);
    EXPECT_EQ(tracker.wand(start + 1s).axes, (std::array<double, 2>{0, 1}));
    const views::WandState second = tracker.wand(start + 2500ms);
    EXPECT_TRUE(second.tracked);
    EXPECT_EQ(second.buttons, 1u << 4);
    const math::Vec3 w = views::pointing_of(second.pointer_to_room);
    EXPECT_NEAR(w[0], -1, 1e-12) << "pointing along -z turned 90° counter-clockwise: along -x";
    EXPECT_EQ(tracker.wand(start + 3500ms).axes, (std::array<double, 2>{0, 1})) << "and round again";
    interaction.script_repeat = false;
    PoseTracker once(tracked(config::TrackingSource::fixed), interaction, start);
    EXPECT_EQ(once.wand(start + 3500ms).buttons, 1u << 4) << "the last step holds";
}

TEST(PoseTracker, PredictMsExtrapolatesTheTrackedHeadAndWandAndOnlyWhileFresh) {
    config::TrackingConfig t = tracked(config::TrackingSource::json);
    t.tracker_to_room = math::identity();
    t.predict_ms = 20;
    PoseTracker tracker(t, config::InteractionConfig{}, start);
    // Head and wand walking along x at 1 m/s, a datagram every 10 ms.
    for (int i = 0; i <= 4; ++i) {
        const double x = 0.01 * i;
        const std::string d = "{\"head\": [1,0,0,0, 0,1,0,0, 0,0,1,0, " + std::to_string(x) + ",1.7,0,1], \"wand\": {\"pose\": [1,0,0,0, 0,1,0,0, 0,0,1,0, " +
                              std::to_string(x) + ",1.0,0,1], \"buttons\": 0, \"axes\": [0, 0]}}";
        ASSERT_TRUE(tracker.on_datagram(d, "127.0.0.1", start + i * 10ms));
        EXPECT_EQ(tracker.last_datagram_moved(), true);
    }
    const auto now = start + 45ms;
    EXPECT_NEAR(math::at(tracker.head(now).head_to_room, 0, 3), 0.04 + 0.005 + 0.020, 1e-9) << "to the tick's time plus predict_ms";
    EXPECT_NEAR(math::at(tracker.wand(now).pointer_to_room, 0, 3), 0.065, 1e-9);
    const std::string same = R"({"head": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.04,1.7,0,1], "wand": {"pose": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.04,1.0,0,1], "buttons": 0, "axes": [0, 0]}})";
    ASSERT_TRUE(tracker.on_datagram(same, "127.0.0.1", start + 46ms));
    EXPECT_FALSE(tracker.last_datagram_moved()) << "the same pose again";
    EXPECT_NEAR(math::at(tracker.head(start + 2s).head_to_room, 0, 3), 0.04, 1e-12) << "a stale pose is not flown on";
    // The head occluded (DTrack: its body missing) is held, not flown on, until it comes back.
    config::TrackingConfig d = tracked(config::TrackingSource::dtrack);
    d.tracker_to_room = math::identity();
    d.predict_ms = 20;
    PoseTracker occluded(d, config::InteractionConfig{}, start);
    for (int i = 0; i <= 4; ++i)
        ASSERT_TRUE(occluded.on_datagram("6d 1 [0 1.0][" + std::to_string(10 * i) + " 1700 0 0 0 0][1 0 0 0 1 0 0 0 1]", "127.0.0.1", start + i * 10ms));
    EXPECT_GT(math::at(occluded.head(start + 45ms).head_to_room, 0, 3), 0.04 + 0.01) << "walking: predicted ahead";
    occluded.on_datagram("6d 1 [0 -1.0][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]", "127.0.0.1", start + 50ms);  // quality −1
    EXPECT_NEAR(math::at(occluded.head(start + 60ms).head_to_room, 0, 3), 0.04, 1e-12) << "occluded: the last pose, not a guess";
    t.predict_ms = 0;
    PoseTracker plain(t, config::InteractionConfig{}, start);
    ASSERT_TRUE(plain.on_datagram(same, "127.0.0.1", start));
    EXPECT_NEAR(math::at(plain.head(start + 5ms).head_to_room, 0, 3), 0.04, 1e-12);
}
