// The gateway's link and frame path over real loopback TCP against the
// reference render server: frames numbered and routed to the nodes of their
// screens, a static head that costs the remote nothing after its frame, and a
// server killed and started again, to which the gateway reconnects.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <condition_variable>
#include <map>
#include <set>
#include <thread>

#include "gateway/gateway_core.hpp"
#include "tests/support/cave_config.hpp"
#include "tests/support/server_fixture.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace hrr::protocol;
using namespace std::chrono_literals;
namespace asio = boost::asio;

namespace {

// What the fan-out would have been given, for the test to wait on and inspect.
class RecordingSink final : public FrameSink {
public:
    void frame_begins(std::uint64_t number, const FrameBegin& begin) override {
        std::lock_guard lock(mutex_);
        views_[number] = begin.views.size();
        timesteps_.insert(begin.timestep);
    }
    std::set<std::int32_t> timesteps() {
        std::lock_guard lock(mutex_);
        return timesteps_;
    }
    void tile(std::uint64_t number, const Tile& t, std::span<const int> nodes) override {
        std::lock_guard lock(mutex_);
        for (int n : nodes) routed_[{number, t.view_id}].insert(n);
        if (t.tile_flags == 0) codecs_.insert({t.codec, t.entropy});
    }
    std::set<std::pair<Codec, Entropy>> codecs() {
        std::lock_guard lock(mutex_);
        return codecs_;
    }
    void frame_ends(std::uint64_t number) override {
        std::lock_guard lock(mutex_);
        ended_.push_back(number);
        changed_.notify_all();
    }
    void frame_cut_off(std::uint64_t number) override {
        std::lock_guard lock(mutex_);
        cut_off_.push_back(number);
    }
    void pose_tick(const cluster::PoseTick& t) override {
        std::lock_guard lock(mutex_);
        last_tick_ = t;
    }
    bool wait_frames(std::size_t n, std::chrono::seconds patience = 20s) {
        std::unique_lock lock(mutex_);
        return changed_.wait_for(lock, patience, [&] { return ended_.size() >= n; });
    }
    std::vector<std::uint64_t> ended() {
        std::lock_guard lock(mutex_);
        return ended_;
    }
    std::set<int> nodes_of(std::uint64_t frame, std::uint16_t view) {
        std::lock_guard lock(mutex_);
        return routed_[{frame, view}];
    }
    std::size_t views_of(std::uint64_t frame) {
        std::lock_guard lock(mutex_);
        return views_[frame];
    }
    cluster::PoseTick last_tick() {
        std::lock_guard lock(mutex_);
        return last_tick_;
    }

private:
    std::mutex mutex_;
    std::condition_variable changed_;
    std::map<std::uint64_t, std::size_t> views_;
    std::map<std::pair<std::uint64_t, std::uint16_t>, std::set<int>> routed_;
    std::vector<std::uint64_t> ended_, cut_off_;
    std::set<std::pair<Codec, Entropy>> codecs_;
    std::set<std::int32_t> timesteps_;
    cluster::PoseTick last_tick_;
};

// A render server of the quad scene on a fixed loopback port, so that it can be started again there.
struct Remote {
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> guard = asio::make_work_guard(io);
    ThreadPool pool{1};
    std::unique_ptr<remote::SceneRenderer> scene;
    std::unique_ptr<remote::RenderServer> server;
    std::shared_ptr<Listener> listener;
    std::thread thread;
    explicit Remote(std::uint16_t port, std::uint32_t timesteps = 1) {
        scene = std::make_unique<remote::SceneRenderer>(std::vector<remote::TriangleMesh>{test::quad("wall", -1.0f, 5.0f)},
                                                        std::vector<remote::TurningPart>{}, timesteps, pool);
        remote::ServerOptions o;
        o.threads = 1;
        server = std::make_unique<remote::RenderServer>(*scene, o);
        listener = std::make_shared<Listener>(io, HostPort{"127.0.0.1", port}, [this](asio::ip::tcp::socket s) { server->serve(std::move(s), true, nullptr); });
        listener->start();
        thread = std::thread([this] { io.run(); });
    }
    ~Remote() {
        server->stop();
        asio::post(io, [this] { listener->stop(); });
        guard.reset();
        thread.join();
    }
    std::uint16_t port() const { return listener->port(); }
};

config::ClusterConfig gateway_config(std::uint16_t port) {
    auto j = test::cave_json();
    j["remote"] = {{"role", "connect"}, {"address", "127.0.0.1:" + std::to_string(port)}, {"reconnect_ms", {50, 200}}, {"timeout_ms", 2000}};
    j["views"] = {{"layout", "screens"}, {"scale", 0.05}};  // 80² pixels a screen
    j["codecs"] = {{"tile_size", 64}};
    return test::valid_config(j);
}

struct Gateway {
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> guard = asio::make_work_guard(io);
    RecordingSink sink;
    GatewayCore core;
    std::thread thread;
    explicit Gateway(config::ClusterConfig c) : core(io, std::move(c), sink) {
        core.start();
        thread = std::thread([this] { io.run(); });
    }
    ~Gateway() {
        asio::post(io, [this] { core.stop(); });
        std::this_thread::sleep_for(50ms);  // BYE goes out
        io.stop();
        thread.join();
    }
};

}  // namespace

TEST(GatewayCore, FramesReachTheNodesOfTheirScreensAndAStaticHeadAsksOnce) {
    Remote remote(0);
    Gateway gateway(gateway_config(remote.port()));
    ASSERT_TRUE(gateway.sink.wait_frames(1)) << "no frame from the render server";
    EXPECT_EQ(gateway.sink.ended().front(), 1u) << "the gateway numbers frames from 1";
    EXPECT_EQ(gateway.sink.views_of(1), 5u) << "four screens, one in stereo";
    EXPECT_EQ(gateway.sink.nodes_of(1, 0), (std::set<int>{1}));
    EXPECT_EQ(gateway.sink.nodes_of(1, 1), (std::set<int>{2}));
    EXPECT_EQ(gateway.sink.nodes_of(1, 2), (std::set<int>{3}));
    EXPECT_EQ(gateway.sink.nodes_of(1, 3), (std::set<int>{3}));
    EXPECT_EQ(gateway.sink.nodes_of(1, 4), (std::set<int>{4}));
    // The head does not move: nothing more is asked, however many ticks pass.
    std::this_thread::sleep_for(500ms);
    const auto s = gateway.core.stats();
    EXPECT_EQ(s.requested, 1u);
    EXPECT_EQ(s.frames.complete, 1u);
    EXPECT_GE(s.ticks, 15u) << "60 Hz ticks go on";
    EXPECT_EQ(s.link.state, LinkState::up);
    EXPECT_EQ(s.link.connects, 1u);
    EXPECT_GT(s.link.bytes_in, 5u * 2 * 48) << "five views of tiles (JPEG, QUANT24, LZ4: a few kB)";
    EXPECT_GT(s.link.bytes_out, 0u);
    EXPECT_GT(s.latency_ms.max, 0.0);
    EXPECT_TRUE(gateway.sink.last_tick().flags & cluster::tick_flag::link_up);
}

TEST(GatewayCore, ARestartedServerIsReconnectedToAndAskedAgain) {
    std::uint16_t port = 0;
    auto remote = std::make_unique<Remote>(0);
    port = remote->port();
    Gateway gateway(gateway_config(port));
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    remote.reset();  // the server goes away
    for (int tries = 0; tries < 100 && gateway.core.stats().link.state == LinkState::up; ++tries) std::this_thread::sleep_for(20ms);
    EXPECT_NE(gateway.core.stats().link.state, LinkState::up);
    for (int tries = 0; tries < 50 && (gateway.sink.last_tick().flags & cluster::tick_flag::link_up); ++tries) std::this_thread::sleep_for(20ms);
    EXPECT_FALSE(gateway.sink.last_tick().flags & cluster::tick_flag::link_up) << "the next ticks tell the nodes the link is down";
    remote = std::make_unique<Remote>(port);  // and comes back on the same port
    ASSERT_TRUE(gateway.sink.wait_frames(2)) << "no frame after the reconnect";
    const auto s = gateway.core.stats();
    EXPECT_EQ(s.link.connects, 2u);
    EXPECT_EQ(gateway.sink.ended()[1], 2u) << "frame numbers go on across the reconnect";
    EXPECT_EQ(s.requested, 2u) << "asked again after the reconnect, though the head did not move";
}

TEST(GatewayCore, InDecodeModeTheNodesGetRawTiles) {
    Remote remote(0);
    auto c = gateway_config(remote.port());
    c.gateway.tiles = config::TileHandling::decode;
    c.codecs.leave_out_background = c.codecs.leave_out_unchanged = false;  // every tile carries pixels
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    EXPECT_EQ(gateway.sink.codecs(), (std::set<std::pair<Codec, Entropy>>{{Codec::rgba8, Entropy::none}, {Codec::f32, Entropy::none}}))
        << "JPEG and QUANT24+LZ4 on the link, raw to the nodes";
    EXPECT_EQ(gateway.sink.nodes_of(1, 4), (std::set<int>{4}));
}

TEST(GatewayCore, InForwardModeTheNodesGetTheLinksOwnBytes) {
    Remote remote(0);
    auto c = gateway_config(remote.port());
    c.codecs.leave_out_background = c.codecs.leave_out_unchanged = false;
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    const auto codecs = gateway.sink.codecs();
    EXPECT_TRUE(codecs.count({Codec::jpeg, Entropy::none}));
    EXPECT_FALSE(codecs.count({Codec::rgba8, Entropy::none}));
}

TEST(GatewayCore, PlayFpsStepsThroughTheRemotesTimestepsAndAsksForEach) {
    Remote remote(0, 4);
    auto c = gateway_config(remote.port());
    c.scene.play_fps = 20;
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(6));
    EXPECT_GE(gateway.sink.timesteps().size(), 3u) << "the head is still, the timesteps move";
    EXPECT_GE(gateway.core.stats().requested, 6u);
}
