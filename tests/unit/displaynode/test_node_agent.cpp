// The display node's loop without MPI: an in-process link, a barrier that records its rounds, the CPU's
// reprojection and a clock of the test's own. Missed ticks still meet the other nodes' rounds; a tick
// that changes nothing is not drawn again; the frame a round agreed on is shown from the next tick; a
// frame that comes between ticks joins the next agreement; the link-down mark appears after
// display.link_indicator_s of the test's clock; a report once a second of it; and run() gives up after
// 30 s of it without a message, or 5 s after a signal, at once.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <vector>

#include "common/math/camera.hpp"
#include "common/time/clock.hpp"
#include "displaynode/reproject/eye_reprojection.hpp"
#include "displaynode/node_agent.hpp"
#include "displaynode/receive/node_link.hpp"
#include "views/view_planner.hpp"
#include "tests/support/cave_config.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace std::chrono_literals;
namespace cluster = hrr::protocol::cluster;
namespace dn = hrr::displaynode;

namespace {

// Every node's windows are this node's: a cluster of one whose rounds the test can read and make late.
class RecordingBarrier final : public dn::SwapBarrier {
public:
    std::optional<dn::SwapRound> arrive(const dn::FrameWindow& mine, std::chrono::milliseconds) override {
        arrivals.push_back(mine);
        dn::SwapRound round{mine, late, late};
        return round;
    }
    std::vector<dn::FrameWindow> arrivals;
    bool late = false;
};

config::ClusterConfig one_screen() {
    auto j = test::cave_json();
    j["nodes"] = {{{"rank", 1}}};
    j["screens"] = nlohmann::json::array();
    j["screens"].push_back({{"name", "front"}, {"node", 1}, {"size", {64, 32}}, {"bottom_left", {-2, 0, -1.5}}, {"bottom_right", {2, 0, -1.5}},
                            {"top_left", {-2, 2, -1.5}}});
    j["display"] = {{"reprojection", "adaptive"}, {"link_indicator_s", 2}, {"background", {0, 0, 1}}};
    j["views"] = {{"guard_band", 0}};  // the frames these tests make are the screen's 64×32 exactly
    return test::valid_config(j);
}

struct NodeAgent : ::testing::Test {
    config::ClusterConfig config = one_screen();
    dn::InProcessNodeLink link;
    RecordingBarrier barrier;
    dn::OffscreenPresenter presenter;
    ThreadPool pool{1};
    dn::CpuEyeReprojection reprojection{pool};
    ManualClock clock;
    std::chrono::milliseconds each_reading{0};  // how far the clock moves each time the agent reads it
    dn::NodeAgent agent{config, 1, link, barrier, presenter, pool, reprojection, [this] {
                            clock.advance(each_reading);
                            return clock.now();
                        }};

    // Every message queued is handled.
    void handle_all() {
        for (int i = 0; i < 100000 && link.waiting() > 0; ++i) ASSERT_NE(agent.step(0ms), dn::NodeAgent::Step::nothing);
        ASSERT_EQ(link.waiting(), 0u);
    }
    void tick(std::uint64_t n, double head_x = 0, bool link_up = true, const math::Mat4& model = math::identity()) {
        cluster::PoseTick t;
        t.tick = n;
        t.head = math::translation(head_x, 1.7, 0);
        t.flags = link_up ? cluster::tick_flag::link_up : 0;
        t.model = model;  // scene.to_room is the identity here: N itself
        ASSERT_TRUE(link.deliver(t));
        handle_all();
    }
    // A whole frame of view 0 (the screen's, 64×32): two colour tiles and two depth tiles at mid depth.
    void frame(std::uint64_t number) {
        ASSERT_TRUE(link.deliver(cluster::FrameViews{number, test::frame_for(number, number, test::simple_view(0, 64, 32), 2, 1), true, 0}));
        for (std::uint16_t x : {0, 32}) {
            Tile colour = test::raw_color_tile(number, 0, x, 0, 32, 32);
            std::fill(colour.data.begin(), colour.data.end(), std::uint8_t(200));
            ASSERT_TRUE(link.deliver(cluster::FrameTile{number, std::move(colour)}));
            Tile depth = test::raw_color_tile(number, 0, x, 0, 32, 32);
            depth.layer = Layer::depth;
            depth.codec = Codec::f32;
            const float d = 0.5f;
            for (std::size_t i = 0; i < depth.data.size(); i += 4) std::memcpy(&depth.data[i], &d, 4);
            ASSERT_TRUE(link.deliver(cluster::FrameTile{number, std::move(depth)}));
        }
        ASSERT_TRUE(link.deliver(cluster::FrameMark{number, 4}));
        handle_all();
        agent.wait_until_decoded();
    }
    // A whole frame of `spec` (64×32): a colour ramp across it, the same window depth everywhere.
    void frame_of(std::uint64_t number, const ViewSpec& spec, float window_depth) {
        ASSERT_TRUE(link.deliver(cluster::FrameViews{number, test::frame_for(number, number, spec, 2, 1), true, 0}));
        for (std::uint16_t x0 : {0, 32}) {
            Tile colour = test::raw_color_tile(number, spec.view_id, x0, 0, 32, 32);
            for (std::size_t i = 0; i < colour.data.size(); i += 4) {
                const std::size_t x = x0 + (i / 4) % 32;
                colour.data[i] = std::uint8_t(x * 4);
                colour.data[i + 1] = std::uint8_t(255 - x * 4);
                colour.data[i + 2] = 0;
                colour.data[i + 3] = 255;
            }
            ASSERT_TRUE(link.deliver(cluster::FrameTile{number, std::move(colour)}));
            Tile depth = test::raw_color_tile(number, spec.view_id, x0, 0, 32, 32);
            depth.layer = Layer::depth;
            depth.codec = Codec::f32;
            for (std::size_t i = 0; i < depth.data.size(); i += 4) std::memcpy(&depth.data[i], &window_depth, 4);
            ASSERT_TRUE(link.deliver(cluster::FrameTile{number, std::move(depth)}));
        }
        ASSERT_TRUE(link.deliver(cluster::FrameMark{number, 4}));
        handle_all();
        agent.wait_until_decoded();
    }
};

// Pixels whose colour differs between two images of the same size.
std::size_t differing(const Image<Rgba8>& a, const Image<Rgba8>& b) {
    std::size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) n += !(a.at(x, y) == b.at(x, y));
    return n;
}

}  // namespace

TEST_F(NodeAgent, MissedTicksAreArrivedForSoTheRoundsStillMeetTheOtherNodes) {
    tick(1);
    EXPECT_EQ(barrier.arrivals.size(), 1u);
    tick(5);  // ticks 2, 3 and 4 went to this node no more (it was slow): a round for each, then its own
    EXPECT_EQ(barrier.arrivals.size(), 5u);
    EXPECT_EQ(agent.figures().ticks, 2u);
    EXPECT_EQ(agent.figures().swaps, 2u);
    tick(5);  // the same tick again opens no round of the past
    EXPECT_EQ(barrier.arrivals.size(), 6u);
}

TEST_F(NodeAgent, ATickThatChangesNothingIsPresentedAgainUndrawn) {
    tick(1, 0.0);
    tick(2, 0.0);
    EXPECT_EQ(agent.figures().redraws_skipped, 1u);
    tick(3, 0.1);  // the head moved
    EXPECT_EQ(agent.figures().redraws_skipped, 1u);
    EXPECT_EQ(agent.figures().swaps, 3u);
    ASSERT_TRUE(presenter.last("front"));
}

TEST_F(NodeAgent, TheAgreedFrameIsDrawnFromTheTickAfterTheRound) {
    frame(1);
    tick(1, 0.0);
    ASSERT_EQ(barrier.arrivals.size(), 1u);
    EXPECT_EQ(barrier.arrivals[0].top, 1u);  // this node had it complete
    EXPECT_EQ(agent.figures().presented_frame, 0u);  // drawn before the round agreed on it
    EXPECT_EQ(agent.current_frame(), 1u);
    tick(2, 0.0);
    EXPECT_EQ(agent.figures().presented_frame, 1u);
    EXPECT_EQ(agent.figures().redraws_skipped, 0u);  // the same head, a new frame: drawn
}

TEST_F(NodeAgent, ALateRoundSwitchesNoFrame) {
    frame(1);
    barrier.late = true;
    tick(1);
    EXPECT_EQ(agent.current_frame(), 0u);
    EXPECT_EQ(agent.figures().late_swaps, 1u);
    barrier.late = false;
    tick(2);
    EXPECT_EQ(agent.current_frame(), 1u);
}

TEST_F(NodeAgent, AFrameThatComesBetweenTicksJoinsTheNextRound) {
    tick(1);
    EXPECT_EQ(barrier.arrivals.back().top, 0u);
    frame(2);
    tick(2);
    EXPECT_EQ(barrier.arrivals.back().top, 2u);
    EXPECT_EQ(agent.current_frame(), 2u);
    tick(3);
    EXPECT_EQ(agent.figures().presented_frame, 2u);
}

TEST_F(NodeAgent, TheLinkDownMarkAppearsOnlyAfterTheIndicatorTime) {
    auto corner_is_red = [&] {
        const auto image = presenter.last("front");
        EXPECT_TRUE(image);
        if (!image) return false;
        const Rgba8 p = image->at(8, 8);  // inside the mark: 8 pixels, 4 from the corner
        return p.r > 200 && p.g < 100 && p.b < 100;
    };
    tick(1, 0.0, false);  // the link went down now
    EXPECT_FALSE(corner_is_red());
    clock.advance(1900ms);
    tick(2, 0.0, false);
    EXPECT_FALSE(corner_is_red());
    clock.advance(100ms);  // 2 s down: display.link_indicator_s
    tick(3, 0.0, false);
    EXPECT_TRUE(corner_is_red());
    tick(4, 0.0, true);  // back up: the mark goes at once
    EXPECT_FALSE(corner_is_red());
}

TEST_F(NodeAgent, ReportsOnceASecondOfItsClockWithTheRateOverThatSecond) {
    for (std::uint64_t n = 1; n <= 30; ++n) {
        tick(n, 0.01 * double(n));
        clock.advance(20ms);
    }
    // 600 ms: no report yet
    EXPECT_TRUE(link.reports().empty());
    for (std::uint64_t n = 31; n <= 60; ++n) {
        clock.advance(20ms);
        tick(n, 0.01 * double(n));
    }
    ASSERT_EQ(link.reports().size(), 1u);  // at 1 s of the clock, after 50 swaps
    EXPECT_EQ(link.reports()[0].rank, 1u);
    EXPECT_EQ(link.reports()[0].swaps, 50u);
    EXPECT_NEAR(link.reports()[0].local_fps, 50.0, 1e-9);
}

TEST_F(NodeAgent, StopFinishesTheLink) {
    ASSERT_TRUE(link.deliver(cluster::Stop{}));
    EXPECT_EQ(agent.step(0ms), dn::NodeAgent::Step::stop);
    EXPECT_TRUE(link.finished());
    EXPECT_EQ(agent.step(0ms), dn::NodeAgent::Step::nothing);
}

TEST_F(NodeAgent, RunGivesUpWhenNothingComesFromTheGatewayFor30Seconds) {
    each_reading = 250ms;
    const auto start = clock.now();
    agent.run(std::chrono::seconds(30));
    const auto waited = clock.now() - start;
    EXPECT_GE(waited, 30s);
    EXPECT_LT(waited, 31s);
}

TEST_F(NodeAgent, RunKeepsGoingWhileMessagesComeAndStopsOnStop) {
    each_reading = 1s;
    for (std::uint64_t n = 1; n <= 40; ++n) {  // 40 s of ticks, a few seconds apart: never 30 s of silence
        cluster::PoseTick t;
        t.tick = n;
        ASSERT_TRUE(link.deliver(t));
    }
    ASSERT_TRUE(link.deliver(cluster::Stop{}));
    agent.run(std::chrono::seconds(30));
    EXPECT_EQ(agent.figures().ticks, 40u);
    EXPECT_TRUE(link.finished());
}

TEST_F(NodeAgent, ASignalStopsRunFiveSecondsLaterWithoutAStopFromTheGateway) {
    each_reading = 100ms;
    std::atomic<bool> signalled{true};
    const auto start = clock.now();
    agent.run(std::chrono::seconds(30), &signalled);
    const auto waited = clock.now() - start;
    EXPECT_GE(waited, 5s);
    EXPECT_LT(waited, 6s);
    EXPECT_FALSE(link.finished()) << "no Stop came: the gateway was not told this node is done";
}

TEST_F(NodeAgent, EachTickIsDrawnWithItsNavigationWhileTheRemoteIsStalled) {
    // The screen's own view of the head at (0, 1.7, 0), as the gateway requests it; the surface 0.5 m before the wall.
    ViewSpec spec = hrr::views::plan_views(config, hrr::views::HeadPose{math::translation(0, 1.7, 0)}).views.at(0).spec;
    const float depth = 0.6f;  // reversed, [0, 1]: a plane behind the screen
    frame_of(1, spec, depth);
    tick(1);
    tick(2);
    ASSERT_EQ(agent.figures().presented_frame, 1u);
    const Image<Rgba8> still = *presenter.last("front");
    // No frame comes; the viewer flies 0.3 m to the left (the scene 0.3 m to the right) and the image follows at once.
    const math::Mat4 flown = math::translation(0.3, 0, 0);
    tick(3, 0, true, flown);
    const Image<Rgba8> moved = *presenter.last("front");
    EXPECT_GT(differing(still, moved), still.width() * still.height() / 4u) << "the tick's N moved the image";
    EXPECT_EQ(agent.figures().presented_frame, 1u) << "with the frame it had";
    // The same picture as a frame rendered for the flown model seen with no navigation: N · scene.to_room
    // is what a frame's model says, and the nodes reproject from the one to the other.
    ViewSpec rendered_for_n = spec;
    rendered_for_n.model = *math::inverse(flown);
    frame_of(2, rendered_for_n, depth);
    tick(4, 0, true, math::identity());
    tick(5, 0, true, math::identity());
    ASSERT_EQ(agent.figures().presented_frame, 2u);
    // Where frame 1 flown had surface, frame 2 shows the same. The rim it left open (the flight's 0.3 m) frame 2
    // leaves open too, and there frame 1, the frame agreed on before and rendered for this very model, fills it
    // (hole_fill.hpp): as frame 1 showed it still.
    const Image<Rgba8> after = *presenter.last("front");
    const Rgba8 background{0, 0, 255, 255};  // display.background [0, 0, 1]
    std::size_t rim = 0, unlike_moved = 0, unlike_still = 0;
    for (int y = 0; y < after.height(); ++y)
        for (int x = 0; x < after.width(); ++x) {
            if (moved.at(x, y) != background) {
                unlike_moved += after.at(x, y) != moved.at(x, y);
                continue;
            }
            ++rim;
            unlike_still += after.at(x, y) != still.at(x, y);
        }
    EXPECT_GT(rim, std::size_t(still.height()) * 4) << "the flight opened the rim";
    EXPECT_LE(unlike_moved, std::size_t(still.width()));
    EXPECT_LE(unlike_still, std::size_t(still.height()));
    // Navigated to the model frame 2 was rendered for: the still picture again.
    tick(6, 0, true, rendered_for_n.model);
    EXPECT_LE(differing(still, *presenter.last("front")), std::size_t(still.width()));
}

TEST_F(NodeAgent, TheTicksClipPlaneHidesWhatItCutsAwayBeforeTheRemoteDoes) {
    const ViewSpec spec = hrr::views::plan_views(config, hrr::views::HeadPose{math::translation(0, 1.7, 0)}).views.at(0).spec;
    frame_of(1, spec, 0.6f);
    tick(1);
    tick(2);
    ASSERT_EQ(agent.figures().presented_frame, 1u);
    const Image<Rgba8> whole = *presenter.last("front");
    const Rgba8 blue{0, 0, 255, 255};
    for (int y = 0; y < whole.height(); ++y) ASSERT_NE(whole.at(whole.width() - 2, y), blue) << "the frame covers the right side before the cut";
    cluster::PoseTick cut;
    cut.tick = 3;
    cut.head = math::translation(0, 1.7, 0);
    cut.flags = cluster::tick_flag::link_up;
    cut.clip_plane = {1, 0, 0, 0};  // removes x > 0: the right half of the wall before the viewer
    ASSERT_TRUE(link.deliver(cut));
    handle_all();
    const Image<Rgba8> halved = *presenter.last("front");
    const Rgba8 background{0, 0, 255, 255};  // display.background [0, 0, 1]
    for (int y = 0; y < halved.height(); ++y) {
        EXPECT_EQ(halved.at(halved.width() - 2, y), background) << "right, row " << y;
        EXPECT_EQ(halved.at(1, y), whole.at(1, y)) << "left, row " << y;
    }
}

TEST_F(NodeAgent, AWandThatMovesIsDrawnAgainAndALostOneNoMore) {
    frame(1);
    tick(1);
    tick(2);
    cluster::PoseTick pointing;
    pointing.head = math::translation(0, 1.7, 0);
    pointing.flags = cluster::tick_flag::link_up | cluster::tick_flag::wand_tracked;
    pointing.wand = math::translation(0.3, 1.2, -0.3);
    const auto deliver = [&](std::uint64_t n) {
        pointing.tick = n;
        ASSERT_TRUE(link.deliver(pointing));
        handle_all();
    };
    const std::uint64_t skipped = agent.figures().redraws_skipped;
    deliver(3);
    deliver(4);
    EXPECT_EQ(agent.figures().redraws_skipped, skipped + 1) << "the same wand: presented again undrawn";
    pointing.wand = math::translation(0.35, 1.2, -0.3);
    deliver(5);
    EXPECT_EQ(agent.figures().redraws_skipped, skipped + 1) << "the ray moved with the wand";
    pointing.flags = cluster::tick_flag::link_up;
    deliver(6);
    pointing.wand = math::translation(0.9, 1.2, -0.3);
    deliver(7);
    EXPECT_EQ(agent.figures().redraws_skipped, skipped + 2) << "an untracked wand's pose draws nothing";
}

TEST_F(NodeAgent, ASwapThatShowsMotionIsReportedAtOnceAndAStillOneIsNot) {
    tick(1);
    ASSERT_EQ(link.swaps().size(), 1u) << "the first swap shows a pose it never showed";
    EXPECT_EQ(link.swaps().back().tick, 1u);
    EXPECT_EQ(link.swaps().back().rank, 1u);
    tick(2);
    frame(1);
    tick(3);  // the same head: a new frame drawn, but nobody moved
    EXPECT_EQ(link.swaps().size(), 1u);
    tick(4, 0.1);
    ASSERT_EQ(link.swaps().size(), 2u) << "the head moved";
    EXPECT_EQ(link.swaps().back().tick, 4u);
    tick(5, 0.1, true, math::translation(0, 0, -0.2));
    ASSERT_EQ(link.swaps().size(), 3u) << "the scene was flown";
    EXPECT_EQ(link.swaps().back().tick, 5u);
    tick(6, 0.1, true, math::translation(0, 0, -0.2));
    EXPECT_EQ(link.swaps().size(), 3u);
}
