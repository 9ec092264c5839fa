// The gateway's link and frame path over real loopback TCP against the
// reference render server: frames numbered and routed to the nodes of their
// screens, a static head that costs the remote nothing after its frame, a
// server killed and started again, to which the gateway reconnects, and TLS
// with good and bad certificates. Against a scripted server that writes HRR/1
// by hand: what /status says is exactly what the script sent.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <atomic>
#include <condition_variable>
#include <future>
#include <map>
#include <set>
#include <thread>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "gateway/gateway_core.hpp"
#include "gateway/status/status_json.hpp"
#include "gateway/status/status_server.hpp"
#include "protocol/tls.hpp"
#include "tests/support/cave_config.hpp"
#include "tests/support/http_exchange.hpp"
#include "tests/support/raw_peer.hpp"
#include "tests/support/server_fixture.hpp"
#include "tests/support/tls_certificates.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace hrr::protocol;
using namespace std::chrono_literals;
namespace asio = boost::asio;

namespace {

// What the fan-out would have been given, for the test to wait on and inspect.
class RecordingSink final : public FrameSink {
public:
    void frame_begins(std::uint64_t number, const FrameBegin& begin, bool screen_views) override {
        std::lock_guard lock(mutex_);
        views_[number] = begin.views.size();
        screen_views_[number] = screen_views;
        timesteps_.insert(begin.timestep);
    }
    std::set<std::int32_t> timesteps() {
        std::lock_guard lock(mutex_);
        return timesteps_;
    }
    void tile(std::uint64_t number, std::shared_ptr<const Tile> tile, std::span<const int> nodes) override {
        const Tile& t = *tile;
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
    std::vector<std::uint64_t> cut_off() {
        std::lock_guard lock(mutex_);
        return cut_off_;
    }
    void pose_tick(const cluster::PoseTick& t) override {
        {
            std::lock_guard lock(mutex_);
            last_tick_ = t;
        }
        changed_.notify_all();
    }
    // Until a tick that `wanted` takes comes (each tick is shown to it once it has come), within `patience`.
    bool wait_tick(const std::function<bool(const cluster::PoseTick&)>& wanted, std::chrono::seconds patience = 20s) {
        std::unique_lock lock(mutex_);
        return changed_.wait_for(lock, patience, [&] { return wanted(last_tick_); });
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
    bool screen_views_of(std::uint64_t frame) {
        std::lock_guard lock(mutex_);
        return screen_views_.at(frame);
    }
    cluster::PoseTick last_tick() {
        std::lock_guard lock(mutex_);
        return last_tick_;
    }
    Intake intake() const override {
        std::lock_guard lock(mutex_);
        return intake_;
    }
    void set_intake(Intake i) {  // both at once: a tick never sees one without the other
        std::lock_guard lock(mutex_);
        intake_ = i;
    }

private:
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    Intake intake_;
    std::map<std::uint64_t, std::size_t> views_;
    std::map<std::uint64_t, bool> screen_views_;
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
    std::atomic<int> accepted{0};  // connections, whatever became of them
    std::thread thread;
    explicit Remote(std::uint16_t port, std::uint32_t timesteps = 1, std::shared_ptr<asio::ssl::context> tls = nullptr) {
        scene = std::make_unique<remote::SceneRenderer>(std::vector<TriangleMesh>{test::quad("wall", -1.0f, 5.0f)},
                                                        std::vector<remote::TurningPart>{}, timesteps, pool);
        remote::ServerOptions o;
        o.threads = 1;
        server = std::make_unique<remote::RenderServer>(*scene, o);
        listener = std::make_shared<Listener>(io, HostPort{"127.0.0.1", port}, [this, tls](asio::ip::tcp::socket s) {
            ++accepted;
            server->serve(std::move(s), true, tls);
        });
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
    // The remote dials the display side instead (hrr-render-server --connect): one connection to `port`.
    void dial(std::uint16_t port) {
        asio::post(io, [this, port] {
            asio::ip::tcp::socket s(io);
            boost::system::error_code ec;
            s.connect({asio::ip::make_address("127.0.0.1"), port}, ec);
            if (!ec) server->serve(std::move(s), false, nullptr);
        });
    }
};

std::size_t open_fds() {
    return std::size_t(std::distance(std::filesystem::directory_iterator("/proc/self/fd"), std::filesystem::directory_iterator{}));
}

config::ClusterConfig gateway_config(std::uint16_t port) {
    auto j = test::cave_json();
    j["remote"] = {{"role", "connect"}, {"address", "127.0.0.1:" + std::to_string(port)}, {"reconnect_ms", {50, 200}}, {"timeout_ms", 2000}};
    // 80² pixels a screen; no lossless refresh of a still scene, so that every test counts only its own requests.
    j["views"] = {{"layout", "screens"}, {"scale", 0.05}, {"refresh", false}};
    j["codecs"] = {{"tile_size", 64}};
    return test::valid_config(j);
}

struct Gateway {
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> guard = asio::make_work_guard(io);
    config::ClusterConfig config;
    RecordingSink sink;
    GatewayCore core;
    StatusServer status;  // GET /status as hrr-gateway serves it (no nodes here)
    std::thread thread;
    explicit Gateway(config::ClusterConfig c, protocol::TimerService& timers = protocol::TimerService::steady())
        : config(std::move(c)), core(io, config, sink, timers), status(io, HostPort{"127.0.0.1", 0}, [this](const HttpRequest&) {
              return HttpReply{200, "application/json", status_json(config, core.stats(), {}).dump(), {}};
          }) {
        core.start();
        status.start();
        thread = std::thread([this] { io.run(); });
    }
    ~Gateway() {
        asio::post(io, [this] {
            core.stop();
            status.stop();
        });
        std::this_thread::sleep_for(50ms);  // BYE goes out
        io.stop();
        thread.join();
    }
    nlohmann::json status_now() { return nlohmann::json::parse(test::http_get_body(status.port(), "/status")); }
};

// A render server that follows a script: it accepts the gateway's connections and speaks HRR/1 by hand.
struct ScriptedServer {
    asio::io_context io;
    asio::ip::tcp::acceptor acceptor{io, {asio::ip::make_address("127.0.0.1"), 0}};
    std::uint16_t port() const { return acceptor.local_endpoint().port(); }
    // The gateway's next connection, within `patience`.
    std::unique_ptr<test::RawPeer> accept(std::chrono::seconds patience = 10s) {
        std::unique_ptr<test::RawPeer> peer;
        acceptor.async_accept([&](const boost::system::error_code& ec, asio::ip::tcp::socket s) {
            if (!ec) peer = std::make_unique<test::RawPeer>(std::move(s));
        });
        io.restart();
        io.run_for(patience);
        return peer;
    }
};

template <class T>
std::optional<T> next_of(test::RawPeer& peer, std::size_t& seen, std::chrono::milliseconds patience = 5s) {
    auto find = [&]() -> std::optional<T> {
        for (; seen < peer.others.size(); ++seen)
            if (auto* m = std::get_if<T>(&peer.others[seen])) {
                T found = *m;
                ++seen;
                return found;
            }
        return std::nullopt;
    };
    if (auto m = find()) return m;
    peer.read_until([](const Message& m) { return std::holds_alternative<T>(m); }, patience);
    return find();
}

// What a scripted frame writes: FRAME_BEGIN for `request`'s views, `tiles` raw colour tiles (of the first
// view, the first of them flagged BACKGROUND when `flag_first`), and FRAME_END unless the frame is to be cut off.
std::size_t send_frame(test::RawPeer& peer, std::uint64_t frame_id, const ViewRequest& request, int tiles, bool flag_first, bool end) {
    FrameBegin begin;
    begin.frame_id = frame_id;
    begin.request_id = request.request_id;
    for (const ViewSpec& v : request.views)
        begin.views.push_back({v, {0, 0, 0, 1}, std::uint16_t((v.width + 63) / 64), std::uint16_t((v.height + 63) / 64)});
    peer.send(begin);
    const ViewSpec& v = request.views.front();
    std::size_t sent = 0;
    for (int i = 0; i < tiles; ++i) {
        Tile t;
        t.frame_id = frame_id;
        t.view_id = v.view_id;
        t.codec = Codec::rgba8;
        t.x = std::uint16_t(64 * (i % begin.views[0].tiles_x));
        t.y = std::uint16_t(64 * (i / begin.views[0].tiles_x));
        t.w = std::uint16_t(std::min(64, v.width - t.x));
        t.h = std::uint16_t(std::min(64, v.height - t.y));
        if (flag_first && i == 0) {
            t.tile_flags = tile_flag::background;  // a flag, no pixels
        } else {
            t.raw_size = std::uint32_t(t.w * t.h * 4);
            t.data.assign(t.raw_size, std::uint8_t(i));
        }
        peer.send(t);
        ++sent;
    }
    if (end) peer.send(FrameEnd{frame_id, std::uint32_t(sent), 1, 0, 0});
    return sent;
}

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

TEST(GatewayCore, NoFrameIsAskedForWhileTheNodesCannotTakeOneAndOneThatReachedNoneIsAskedForAgain) {
    Remote remote(0);
    Gateway gateway(gateway_config(remote.port()));
    ASSERT_TRUE(gateway.sink.wait_frames(1)) << "no frame from the render server";
    // The head does not move, but the frame went to no node (a node's queue was full), and the queue is still
    // full: nothing is asked for while it is, however many ticks pass.
    const auto ticks_before = gateway.core.stats().ticks;
    gateway.sink.set_intake({false, 1});
    std::this_thread::sleep_for(400ms);
    auto s = gateway.core.stats();
    EXPECT_EQ(s.requested, 1u);
    EXPECT_GE(s.ticks, ticks_before + 5) << "60 Hz ticks go on";
    EXPECT_GE(s.held_back, 5u) << "a request due at every tick, and held";
    EXPECT_LE(s.held_back, s.ticks - ticks_before + 1);
    // Room again: what that frame showed is asked for once more, though nothing changed.
    gateway.sink.set_intake({true, 1});
    ASSERT_TRUE(gateway.sink.wait_frames(2)) << "the frame that reached no node was not asked for again";
    const auto held = gateway.core.stats().held_back;
    std::this_thread::sleep_for(300ms);
    s = gateway.core.stats();
    EXPECT_EQ(s.requested, 2u) << "asked once more, not at every tick";
    EXPECT_EQ(s.held_back, held) << "nothing held once there is room";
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

TEST(GatewayCore, TlsWithATrustedCertificateCarriesFrames) {
    const test::TempDir temp("hrr-gw-tls");
    const auto& dir = temp.path();
    const auto cert = test::make_self_signed_certificate(dir, "render.test");
    Remote remote(0, 1, make_tls_context({cert.certificate, cert.private_key, ""}));
    auto c = gateway_config(remote.port());
    c.remote.tls = config::TlsConfig{cert.certificate.string(), "", "", "render.test"};
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(1)) << "no frame over TLS";
    const auto s = gateway.core.stats();
    EXPECT_EQ(s.link.state, LinkState::up);
    EXPECT_GT(s.link.bytes_in, 500u) << "the handshake (a certificate) and the frame's records, on the wire";
}

TEST(GatewayCore, TlsRefusesAnUntrustedCertificateAndTheWrongName) {
    const test::TempDir temp("hrr-gw-badtls");
    const auto& dir = temp.path();
    const auto server_cert = test::make_self_signed_certificate(dir / "server", "render.test");
    const auto other_ca = test::make_self_signed_certificate(dir / "other", "render.test");
    Remote remote(0, 1, make_tls_context({server_cert.certificate, server_cert.private_key, ""}));
    for (const auto& [ca, name] : {std::pair{other_ca.certificate, std::string("render.test")}, std::pair{server_cert.certificate, std::string("elsewhere.test")}}) {
        remote.accepted = 0;
        auto c = gateway_config(remote.port());
        c.remote.tls = config::TlsConfig{ca.string(), "", "", name};
        Gateway gateway(c);
        EXPECT_FALSE(gateway.sink.wait_frames(1, 2s)) << "a frame through an unverified link (CA " << ca << ", name " << name << ")";
        const auto s = gateway.core.stats();
        EXPECT_GE(remote.accepted.load(), 1) << "the gateway did connect";
        EXPECT_GT(s.link.bytes_out, 0u) << "its TLS handshake counts as bytes on the wire";
        EXPECT_GT(s.link.bytes_in, 0u) << "so does the server's certificate";
        EXPECT_EQ(s.link.connects, 0u) << "and refused the server in the TLS handshake";
        EXPECT_NE(s.link.state, LinkState::up);
        EXPECT_EQ(s.frames.received, 0u);
    }
}

TEST(GatewayCore, StatusCountsExactlyWhatAScriptedServerSent) {
    ScriptedServer script;
    auto c = gateway_config(script.port());
    c.tracking.source = config::TrackingSource::scripted;  // the head moves: the gateway keeps asking
    Gateway gateway(c);

    auto first = script.accept();
    ASSERT_TRUE(first) << "the gateway did not connect";
    std::size_t seen = 0;
    ASSERT_TRUE(next_of<Hello>(*first, seen));
    first->hello(default_max_payload, Role::server);
    ASSERT_TRUE(next_of<CodecSettings>(*first, seen)) << "codec settings go out on every connect";
    auto request = next_of<ViewRequest>(*first, seen);
    ASSERT_TRUE(request);
    ASSERT_EQ(request->views.size(), 5u);
    std::size_t tiles = send_frame(*first, 10, *request, 3, true, true);  // complete, one tile flagged
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    auto second = next_of<ViewRequest>(*first, seen);
    ASSERT_TRUE(second);
    tiles += send_frame(*first, 11, *second, 2, false, false);  // cut off: the link goes before its end
    ASSERT_TRUE(first->close_gracefully()) << "the gateway did not see the link end";
    const std::size_t first_bytes = first->bytes_written_;

    auto again = script.accept();
    ASSERT_TRUE(again) << "the gateway did not reconnect";
    seen = 0;
    ASSERT_TRUE(next_of<Hello>(*again, seen));
    again->hello(default_max_payload, Role::server);
    ASSERT_TRUE(next_of<CodecSettings>(*again, seen));
    auto third = next_of<ViewRequest>(*again, seen);
    ASSERT_TRUE(third) << "asked again after the reconnect";
    tiles += send_frame(*again, 1, *third, 4, false, true);  // a new connection may number its frames anew
    ASSERT_TRUE(gateway.sink.wait_frames(2));
    const std::size_t bytes = first_bytes + again->bytes_written_;

    const auto ended = gateway.sink.ended();
    const auto cut = gateway.sink.cut_off();
    ASSERT_EQ(cut.size(), 1u);
    EXPECT_EQ(ended, (std::vector<std::uint64_t>{1, 2})) << "numbers count complete frames, across the reconnect";
    EXPECT_EQ(cut.front(), 2u) << "the cut-off frame had number 2, which the next frame takes again";

    const auto j = gateway.status_now();
    EXPECT_EQ(j["link"]["bytes_in"], bytes) << "every byte the script wrote, over both connections";
    EXPECT_EQ(j["link"]["connects"], 2);
    EXPECT_EQ(j["link"]["state"], "up");
    EXPECT_EQ(j["frames"]["received"], 3);
    EXPECT_EQ(j["frames"]["complete"], 2);
    EXPECT_EQ(j["frames"]["cut_off"], 1);
    EXPECT_EQ(j["tiles"]["received"], tiles);
    EXPECT_EQ(j["tiles"]["left_out"], 1) << "the BACKGROUND tile travels as a flag; the others went to the front screen's node";
    EXPECT_GE(j["frames"]["requested"], 3) << "at least the three answered (the moving head keeps asking)";
}

TEST(GatewayCore, SettingsChangeWhileTheLinkStaysUp) {
    Remote remote(0);
    auto c = gateway_config(remote.port());
    c.codecs.leave_out_background = c.codecs.leave_out_unchanged = false;
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::jpeg, Entropy::none}));

    // As SIGHUP applies a reloaded file: raw colour, and the gateway decoding the depth for the nodes.
    auto reloaded = c;
    reloaded.codecs.color = config::ColorCodec::rgba8;
    reloaded.gateway.tiles = config::TileHandling::decode;
    reloaded.nodes.clear();  // what may not change while running is not taken from the reload
    std::promise<std::string> changed;
    asio::post(gateway.io, [&] { changed.set_value(gateway.core.apply_settings(reloaded)); });
    EXPECT_EQ(changed.get_future().get(), "codecs, gateway.tiles");
    ASSERT_TRUE(gateway.sink.wait_frames(2)) << "the head stood still, but new settings are asked for";
    const auto s = gateway.core.stats();
    EXPECT_EQ(s.link.connects, 1u) << "the link stayed up";
    EXPECT_EQ(s.requested, 2u);
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::f32, Entropy::none})) << "frame 2 decoded at the gateway";
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::rgba8, Entropy::none}));

    std::promise<std::string> unchanged;
    asio::post(gateway.io, [&] { unchanged.set_value(gateway.core.apply_settings(reloaded)); });
    EXPECT_EQ(unchanged.get_future().get(), "nothing");
}

TEST(GatewayCore, ALayoutChangeReachesTheNodesWithTheFramesPlannedByIt) {
    Remote remote(0);
    auto c = gateway_config(remote.port());
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    const std::uint64_t first = gateway.sink.ended().front();
    EXPECT_TRUE(gateway.sink.screen_views_of(first)) << "view i is screen i's own";
    EXPECT_EQ(gateway.sink.last_tick().eye_separation_m, c.display.eye_separation_m);

    // As POST /settings applies {"views": {"layout": "cubemap5"}, "display": {"eye_separation_m": 0.07}}.
    auto next = c;
    next.views.layout = config::Layout::cubemap5;
    next.views.face_size = 64;
    next.display.eye_separation_m = 0.07;
    std::promise<std::string> changed;
    asio::post(gateway.io, [&] { changed.set_value(gateway.core.apply_settings(next)); });
    EXPECT_EQ(changed.get_future().get(), "views, display.eye_separation_m");
    ASSERT_TRUE(gateway.sink.wait_frames(2));
    const std::uint64_t second = gateway.sink.ended().back();
    EXPECT_FALSE(gateway.sink.screen_views_of(second)) << "a cube frame: any face may show on any screen";
    EXPECT_EQ(gateway.sink.views_of(second), 5u);
    EXPECT_EQ(gateway.core.stats().link.connects, 1u);
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (gateway.sink.last_tick().eye_separation_m != 0.07 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
    EXPECT_EQ(gateway.sink.last_tick().eye_separation_m, 0.07) << "the nodes' eyes follow the running separation";
}

TEST(GatewayCore, CodecsAutoLearnsFromFramesAndAReloadKeepsOrEndsIt) {
    Remote remote(0);
    auto c = gateway_config(remote.port());
    c.codecs.automatic = true;  // the default chain, JPEG / QUANT24+LZ4, is one of codecs.auto's: it starts there
    c.tracking.source = config::TrackingSource::scripted;  // a moving head: frame after frame
    c.tracking.script_period_s = 2;
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(3));
    std::optional<AutoCodecFigures> figures;
    for (int i = 0; i < 250 && !figures; ++i, std::this_thread::sleep_for(20ms)) figures = gateway.core.stats().auto_codecs;
    ASSERT_TRUE(figures) << "no frame was learnt from";
    EXPECT_FALSE(figures->chain.empty());
    const auto status = gateway.status_now();
    ASSERT_TRUE(status["codecs_auto"].is_object()) << status.dump();
    EXPECT_EQ(status["codecs_auto"]["chain"], figures->chain);
    EXPECT_TRUE(status["codecs_auto"]["reason"].is_string());
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::jpeg, Entropy::none})) << "frames of the starting chain";

    // The same file again keeps the running choice; one with codecs.auto off ends it.
    std::promise<std::string> same;
    asio::post(gateway.io, [&] { same.set_value(gateway.core.apply_settings(c)); });
    EXPECT_EQ(same.get_future().get(), "nothing");
    auto off = c;
    off.codecs.automatic = false;
    std::promise<std::string> ended;
    asio::post(gateway.io, [&] { ended.set_value(gateway.core.apply_settings(off)); });
    EXPECT_NE(ended.get_future().get().find("codecs"), std::string::npos);
    bool gone = false;
    for (int i = 0; i < 250 && !gone; ++i, std::this_thread::sleep_for(20ms)) gone = !gateway.core.stats().auto_codecs;
    EXPECT_TRUE(gone) << "/status no longer shows a choice";
    EXPECT_TRUE(gateway.status_now()["codecs_auto"].is_null());
}

// The script's side of a new link: the gateway's connection accepted, its HELLO answered, its first
// request read.
void answer_hello(ScriptedServer& script, std::unique_ptr<test::RawPeer>& peer, std::size_t& seen, std::optional<ViewRequest>& request) {
    peer = script.accept();
    ASSERT_TRUE(peer) << "the gateway did not connect";
    ASSERT_TRUE(next_of<Hello>(*peer, seen));
    peer->hello(default_max_payload, Role::server);
    request = next_of<ViewRequest>(*peer, seen);
    ASSERT_TRUE(request);
}

// A remote that keeps the link alive but never ends its frame: the request is sent again once it
// has waited remote.timeout_ms, the link stays up, and the frame still completes when its end comes.
TEST(GatewayCore, AFrameThatNeverEndsCostsAResentRequestNotTheLink) {
    ScriptedServer script;
    auto c = gateway_config(script.port());
    c.remote.timeout_ms = 600;
    c.remote.heartbeat_ms = 100;
    Gateway gateway(c);
    std::size_t seen = 0;
    std::unique_ptr<test::RawPeer> peer;
    std::optional<ViewRequest> request;
    ASSERT_NO_FATAL_FAILURE(answer_hello(script, peer, seen, request));
    const std::size_t tiles = send_frame(*peer, 5, *request, 2, false, false);  // begun, never ended
    std::optional<ViewRequest> again;
    for (int i = 0; i < 30 && !again; ++i) {  // 3 s at most; something every 100 ms keeps the link alive
        peer->send(AnimationInfo{1, 0});
        peer->read_until([](const Message& m) { return std::holds_alternative<ViewRequest>(m); }, 100ms);
        for (; seen < peer->others.size(); ++seen)
            if (auto* r = std::get_if<ViewRequest>(&peer->others[seen])) again = *r;
    }
    ASSERT_TRUE(again) << "the unanswered request was not sent again";
    EXPECT_GT(again->request_id, request->request_id) << "under a new id";
    auto s = gateway.core.stats();
    EXPECT_GE(s.timed_out, 1u);
    EXPECT_EQ(s.link.state, LinkState::up);
    EXPECT_EQ(s.link.connects, 1u);
    EXPECT_EQ(s.frames.complete, 0u);
    peer->send(FrameEnd{5, std::uint32_t(tiles), 1, 0, 0});
    ASSERT_TRUE(gateway.sink.wait_frames(1)) << "the frame completes when its end comes at last";
}

// The link's timeouts on a clock the test moves: remote.timeout_ms (5 s) of silence from the remote, and
// the gateway's heartbeat before it, in no time.
TEST(GatewayCore, ARemoteSilentForTimeoutMsIsCutOnTheGatewaysClock) {
    ScriptedServer script;
    auto c = gateway_config(script.port());
    c.remote.timeout_ms = 5000;
    c.remote.heartbeat_ms = 1000;
    protocol::ManualTimerService clock;
    Gateway gateway(c, clock);
    std::size_t seen = 0;
    std::unique_ptr<test::RawPeer> peer;
    std::optional<ViewRequest> request;
    ASSERT_NO_FATAL_FAILURE(answer_hello(script, peer, seen, request));
    // Armed by now: the tick, the heartbeat and the idle timeout; a write's timeout (20 s) ends later whenever it is armed.
    ASSERT_TRUE(clock.wait_until_waiting(3, 10s)) << "the tick, the heartbeat and the idle timeout were not all armed";
    clock.advance(4999ms);
    ASSERT_TRUE(next_of<Ping>(*peer, seen)) << "no heartbeat within the timeout";
    clock.advance(1ms);
    const auto error = peer->read_error();
    ASSERT_TRUE(error) << "the silent remote was not cut off";
    EXPECT_EQ(error->code, ErrorCode::timeout);
    EXPECT_EQ(gateway.core.stats().link.connects, 1u);
}

// Listening, a connection that never says HELLO is given up after the handshake timeout (remote.timeout_ms,
// 15 s here: below a write's 20 s timeout, which then cannot end first) of the gateway's clock, counted as a
// failed attempt; the next connection becomes the link.
TEST(GatewayCore, ListeningASilentConnectionIsGivenUpAfterTheHandshakeTimeout) {
    auto c = gateway_config(0);
    c.remote.role = config::LinkRole::listen;
    c.remote.address = {"127.0.0.1", 0};
    c.remote.timeout_ms = 15000;
    protocol::ManualTimerService clock;
    Gateway gateway(c, clock);
    const auto port = gateway.core.link_listening_port();
    ASSERT_TRUE(port);
    asio::io_context io;
    test::RawPeer silent(io, *port);
    silent.read_until([](const Message& m) { return std::holds_alternative<Hello>(m); }, 10s);
    ASSERT_TRUE(clock.wait_until_waiting(2, 10s)) << "the tick and the connection's handshake timeout were not armed";
    clock.advance(14s);
    EXPECT_FALSE(silent.read_error(0ms)) << "given up before the handshake timeout";
    clock.advance(1s);
    const auto error = silent.read_error();
    ASSERT_TRUE(error) << "the silent connection was not given up (closed: " << silent.closed_ << ", " << silent.others.size() << " messages, "
                       << silent.bytes_read_ << " bytes)";
    EXPECT_EQ(error->code, ErrorCode::timeout);
    EXPECT_NE(error->text.find("15000 ms"), std::string::npos) << error->text;
    Remote remote(0);
    remote.dial(*port);
    ASSERT_TRUE(gateway.sink.wait_frames(1, 10s)) << "the next connection did not become the link";
    EXPECT_EQ(gateway.core.stats().link.failed_attempts, 1u);
}

// A flood of small messages (50 000 ANIMATION_INFO) the gateway needs to do nothing with: it reads them all, stays up, and the
// next frame still comes through.
TEST(GatewayCore, AFloodOfTinyMessagesIsReadAndTheLinkGoesOn) {
    ScriptedServer script;
    Gateway gateway(gateway_config(script.port()));
    std::size_t seen = 0;
    std::unique_ptr<test::RawPeer> peer;
    std::optional<ViewRequest> request;
    ASSERT_NO_FATAL_FAILURE(answer_hello(script, peer, seen, request));
    const auto before = gateway.core.stats().link.bytes_in;
    const std::size_t written_before = peer->bytes_written_;
    for (std::uint32_t i = 0; i < 50000; ++i) peer->send(AnimationInfo{1 + i % 7, 0});
    const std::size_t flood = peer->bytes_written_ - written_before;
    send_frame(*peer, 1, *request, 2, false, true);
    ASSERT_TRUE(gateway.sink.wait_frames(1)) << "the frame after the flood";
    const auto s = gateway.core.stats();
    EXPECT_GE(s.link.bytes_in - before, flood) << "every byte of the flood read";
    EXPECT_EQ(s.link.state, LinkState::up);
    EXPECT_EQ(s.link.connects, 1u);
}

// The remote ends the TLS handshake part way: once just after the gateway's ClientHello, once after half
// a record of its answer. Each is an attempt that failed before HELLO, counted, and tried again with
// backoff; the link is never up for it. The real server, once on that port, is the link.
TEST(GatewayCore, ARemoteThatEndsTheTlsHandshakeMidWayIsTriedAgain) {
    const test::TempDir temp("hrr-gw-midtls");
    const auto& dir = temp.path();
    const auto cert = test::make_self_signed_certificate(dir / "server", "render.test");
    std::uint16_t port = 0;
    std::unique_ptr<Gateway> gateway;
    {
        ScriptedServer script;
        port = script.port();
        auto c = gateway_config(port);
        c.remote.tls = config::TlsConfig{cert.certificate.string(), "", "", "render.test"};
        gateway = std::make_unique<Gateway>(c);
        for (const std::vector<std::uint8_t>& answer : {std::vector<std::uint8_t>{},
                                                        // a handshake record announcing 64 bytes, and 2 of them
                                                        std::vector<std::uint8_t>{0x16, 0x03, 0x03, 0x00, 0x40, 0x02, 0x00}}) {
            auto peer = script.accept();
            ASSERT_TRUE(peer) << "the gateway did not try";
            std::array<std::uint8_t, 5> record{};
            boost::system::error_code ec;
            asio::read(peer->socket(), asio::buffer(record), ec);
            ASSERT_FALSE(ec) << ec.message();
            EXPECT_EQ(record[0], 0x16) << "a TLS handshake record first: the ClientHello";
            if (!answer.empty()) peer->send_bytes(answer);
            peer->socket().close();
        }
        for (int i = 0; i < 100 && gateway->core.stats().link.failed_attempts < 2; ++i) std::this_thread::sleep_for(20ms);
        const auto s = gateway->core.stats();
        EXPECT_GE(s.link.failed_attempts, 2u) << "both counted";
        EXPECT_EQ(s.link.connects, 0u);
        EXPECT_NE(s.link.state, LinkState::up);
    }  // that listener goes; the real server comes on its port
    Remote remote(port, 1, make_tls_context({cert.certificate, cert.private_key, ""}));
    ASSERT_TRUE(gateway->sink.wait_frames(1)) << "tried again, and the real server is the link";
    const auto s = gateway->core.stats();
    EXPECT_EQ(s.link.connects, 1u);
    EXPECT_EQ(s.link.state, LinkState::up);
    EXPECT_EQ(gateway->status_now()["link"]["failed_attempts"], s.link.failed_attempts) << "in /status";
}

// Listening, 100 connections in about a second while the link is down: a third close at once, a third
// write garbage, a third hold on and say nothing. The real remote, dialling in among the silent ones,
// is the link at once, not after their handshake timeout; each of the 100 is a failed attempt, the
// silent ones cost the gateway no descriptor once the link is up, and while it is up the next ones
// are refused.
TEST(GatewayCore, ListeningAStormOfConnectionsDoesNotKeepTheRemoteOut) {
    auto c = gateway_config(0);
    c.remote.role = config::LinkRole::listen;
    c.remote.address = {"127.0.0.1", 0};
    c.remote.timeout_ms = 30000;  // how long a silent connection could hold on for, were it waited for
    Gateway gateway(c);
    const auto port = gateway.core.link_listening_port();
    ASSERT_TRUE(port);
    asio::io_context io;
    asio::ip::tcp::socket(io).open(asio::ip::tcp::v4());  // asio makes its reactor's descriptors at the first socket
    Remote remote(0);
    const std::size_t fds_before = open_fds();
    std::vector<asio::ip::tcp::socket> silent;
    const std::string garbage = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
    const auto connect = [&] {
        asio::ip::tcp::socket s(io);
        s.connect({asio::ip::make_address("127.0.0.1"), *port});
        return s;
    };
    for (int i = 0; i < 100; ++i) {
        auto s = connect();
        if (i % 3 == 2) {
            silent.push_back(std::move(s));
        } else {
            if (i % 3 == 1) asio::write(s, asio::buffer(garbage));
            s.close();
        }
        std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(100ms);  // the last ones accepted
    // + 2: a close is posted, so one may still be on its way.
    EXPECT_LE(open_fds(), fds_before + silent.size() + RemoteLink::max_attempts + 2) << "the gateway holds at most that many in their handshakes";
    const auto dialled = std::chrono::steady_clock::now();
    remote.dial(*port);
    for (int i = 0; i < 500 && gateway.core.stats().link.connects == 0; ++i) std::this_thread::sleep_for(20ms);
    const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - dialled).count();
    EXPECT_LT(waited_s, 10.0) << "the remote waited for the silent ones' handshake timeout (30 s)";
    ASSERT_TRUE(gateway.sink.wait_frames(1, 10s)) << "the remote did not get through the storm";
    for (int i = 0; i < 100 && gateway.core.stats().link.failed_attempts < 100; ++i) std::this_thread::sleep_for(20ms);
    auto s = gateway.core.stats();
    EXPECT_EQ(s.link.failed_attempts, 100u) << "closed, garbage, silent: every one ended before HELLO";
    EXPECT_EQ(s.link.connects, 1u);
    // Ours: the silent sockets, the remote's two ends; the gateway's ends of the silent ones are closed.
    EXPECT_LE(open_fds(), fds_before + silent.size() + 2);
    for (int i = 0; i < 20; ++i) connect().close();
    for (int i = 0; i < 100 && gateway.core.stats().link.refused < 20; ++i) std::this_thread::sleep_for(20ms);
    s = gateway.core.stats();
    EXPECT_EQ(s.link.refused, 20u) << "turned away while the link is up";
    EXPECT_EQ(s.link.state, LinkState::up);
    EXPECT_EQ(s.link.connects, 1u);
    EXPECT_EQ(s.frames.cut_off, 0u);
}

TEST(GatewayCore, TheRemotesParametersAreListedSetAndSetAgainAfterAReconnect) {
    auto remote = std::make_unique<Remote>(0);
    const std::uint16_t port = remote->port();
    auto c = gateway_config(port);
    using Shape = config::ParameterSetting::Shape;
    c.scene.parameters["clip_plane"] = {Shape::plane, {0, 0, 1, 2}};
    c.scene.parameters["not_offered"] = {Shape::number, {1, 0, 0, 0}};  // logged once, kept
    Gateway gateway(c);
    auto confirmed = [&](double d) {
        const auto p = gateway.core.stats().parameters;
        return p.size() == 1 && p[0].name == "clip_plane" && p[0].value == ParameterValue{0, 0, 1, d};
    };
    // Sent once the list was whole; the server applies it to the frame asked for after it, and confirms it first.
    ASSERT_TRUE(gateway.sink.wait_frames(2));
    EXPECT_TRUE(confirmed(2)) << gateway.status_now()["parameters"].dump();
    const auto listed = gateway.status_now()["parameters"];
    ASSERT_EQ(listed.size(), 1u);
    EXPECT_EQ(listed[0]["kind"], "plane");
    EXPECT_EQ(listed[0]["value"], nlohmann::json({0, 0, 1, 2}));

    // POST /settings is judged against the list first: nothing is sent for a name or value the server would refuse.
    auto posted = running_settings_of(c);
    std::promise<std::vector<std::string>> judged;
    posted.scene.parameters["clip_plane"] = {Shape::boolean, {1, 0, 0, 0}};
    posted.scene.parameters["shading"] = {Shape::number, {1, 0, 0, 0}};
    asio::post(gateway.io, [&] { judged.set_value(gateway.core.settings_problems(posted)); });
    const auto problems = judged.get_future().get();
    ASSERT_EQ(problems.size(), 2u);
    EXPECT_NE(problems[0].find("/scene/parameters/clip_plane: the server's plane 'clip_plane' takes a plane"), std::string::npos) << problems[0];
    EXPECT_NE(problems[1].find("/scene/parameters/shading: the server announced no such parameter"), std::string::npos) << problems[1];
    posted.scene.parameters.erase("shading");
    posted.scene.parameters["clip_plane"] = {Shape::plane, {0, 0, 1, 3}};
    std::promise<std::vector<std::string>> fine;
    asio::post(gateway.io, [&] { fine.set_value(gateway.core.settings_problems(posted)); });
    EXPECT_TRUE(fine.get_future().get().empty()) << "the file's unannounced name is not the POST's business";
    std::promise<std::string> changed;
    asio::post(gateway.io, [&] { changed.set_value(gateway.core.apply_settings(posted)); });
    EXPECT_EQ(changed.get_future().get(), "scene.parameters");
    ASSERT_TRUE(gateway.sink.wait_frames(3));
    EXPECT_TRUE(confirmed(3));

    // A new server knows nothing of the plane: it is set again, by name.
    remote.reset();
    for (int tries = 0; tries < 100 && gateway.core.stats().link.state == LinkState::up; ++tries) std::this_thread::sleep_for(20ms);
    remote = std::make_unique<Remote>(port);
    ASSERT_TRUE(gateway.sink.wait_frames(5));
    EXPECT_EQ(gateway.core.stats().link.connects, 2u);
    // On a loaded machine the confirmation may be published a moment after the frames: waited for (bounded).
    for (int tries = 0; tries < 500 && !confirmed(3); ++tries) std::this_thread::sleep_for(20ms);
    EXPECT_TRUE(confirmed(3)) << gateway.status_now()["parameters"].dump();
}

TEST(GatewayCore, TheWandCutsTheSceneAndPointsInIt) {
    ScriptedServer script;
    auto j = test::cave_json();
    j["remote"] = {{"role", "connect"}, {"address", "127.0.0.1:" + std::to_string(script.port())}, {"reconnect_ms", {50, 200}}};
    j["views"] = {{"scale", 0.05}};
    // Half a metre before the eyes, pointing ahead, `cut` (button 4) held; the scene in millimetres.
    j["interaction"] = {{"script", {{"steps", {{{"for_s", 100}, {"buttons", {4}}, {"position", {0, 1.2, -0.5}}}}}}}};
    j["scene"] = {{"to_room", {0.001, 0, 0, 0, 0, 0.001, 0, 0, 0, 0, 0.001, 0, 0, 0, 0, 1}}};
    Gateway gateway(test::valid_config(j));
    auto peer = script.accept();
    ASSERT_TRUE(peer);
    std::size_t seen = 0;
    ASSERT_TRUE(next_of<Hello>(*peer, seen));
    peer->hello(default_max_payload, Role::server);
    peer->send(ParameterInfo{0, 1, ParameterKind::plane, 0, 0, {0, 0, 0, 0}, "clip_plane", "Clip", ""});
    const auto pointer = next_of<Pointer>(*peer, seen);
    ASSERT_TRUE(pointer) << "the tracked wand is told to the server";
    EXPECT_EQ(pointer->buttons, 1u << 4);
    EXPECT_NEAR(pointer->pointer_to_scene[14], -500, 1e-9) << "in scene units: millimetres";
    const auto cut = next_of<Parameter>(*peer, seen);
    ASSERT_TRUE(cut) << "the cut's plane as the clip_plane the server announced";
    EXPECT_EQ(cut->parameter_id, 0u);
    // The room plane (0, 0, 1, 0.5) in millimetres: z_mm + 500 <= 0 is kept, normalised.
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(cut->value[i], (ParameterValue{0, 0, 1, 500})[i], 1e-9) << i;
    // The nodes hide the cut-away side at once, in room coordinates.
    ASSERT_TRUE(gateway.sink.wait_tick([](const cluster::PoseTick& t) { return t.clip_plane[3] != 0; }));
    const auto plane = gateway.sink.last_tick().clip_plane;
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(plane[i], (std::array<double, 4>{0, 0, 1, 0.5})[i], 1e-9) << i;
    EXPECT_TRUE(next_of<ViewRequest>(*peer, seen)) << "and a frame with the cut is asked for";
    EXPECT_FALSE(next_of<Parameter>(*peer, seen, 300ms)) << "a wand held still sends the plane once";
    // A POST naming clip_plane wins over the wand's plane, though it only repeats the settings' value.
    auto posted = running_settings_of(gateway.config);
    posted.scene.parameters["clip_plane"] = {config::ParameterSetting::Shape::plane, {0, 0, 0, 0}};
    posted.named = {"/scene", "/scene/parameters", "/scene/parameters/clip_plane"};
    std::promise<std::string> changed;
    asio::post(gateway.io, [&] { changed.set_value(gateway.core.apply_settings(posted)); });
    EXPECT_NE(changed.get_future().get().find("scene.parameters"), std::string::npos);
    const auto undone = next_of<Parameter>(*peer, seen);
    ASSERT_TRUE(undone);
    EXPECT_EQ(undone->value, (ParameterValue{0, 0, 0, 0})) << "no plane";
}

TEST(GatewayCore, AStillSceneGetsALosslessRefreshAndTheFirstChangeEndsIt) {
    Remote remote(0);
    auto c = gateway_config(remote.port());
    for (auto& screen : c.screens) screen.size = {128, 128};  // refreshed at scale 1: small enough for a test
    c.views.scale = 0.5;
    c.views.refresh = config::RefreshConfig{};
    c.views.refresh->after_ms = 100;
    c.views.refresh->max_s = 60;  // a loopback frame's FRAME_BEGIN → FRAME_END is mostly the remote's encoding, not the link
    Gateway gateway(c);
    ASSERT_TRUE(gateway.sink.wait_frames(2, 5s)) << "the first frame, and 100 ms of a still head later its refresh: "
                                                 << gateway.status_now().dump();
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::jpeg, Entropy::none})) << "the first frame's running chain";
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::rgba8, Entropy::lz4})) << "the refresh's lossless colour";
    EXPECT_TRUE(gateway.sink.codecs().count({Codec::f32, Entropy::lz4})) << "and depth";
    const auto s = gateway.core.stats();
    EXPECT_EQ(s.refresh.count, 1u);
    EXPECT_TRUE(s.refresh.in_force);
    EXPECT_EQ(s.requested, 2u);
    EXPECT_EQ(gateway.status_now()["refresh"]["count"], 1);
    // A change: the running codecs again.
    std::promise<void> acted;
    asio::post(gateway.io, [&] {
        gateway.core.act("next");
        acted.set_value();
    });
    acted.get_future().get();
    ASSERT_TRUE(gateway.sink.wait_frames(3));
    EXPECT_FALSE(gateway.core.stats().refresh.in_force);
    // POST /actions refresh: at once, however short the still period.
    std::promise<std::pair<std::string, std::string>> asked;
    asio::post(gateway.io, [&] { asked.set_value({gateway.core.act("refresh"), gateway.core.act("fly")}); });
    const auto [refresh, unknown] = asked.get_future().get();
    EXPECT_TRUE(refresh.empty()) << refresh;
    EXPECT_NE(unknown.find("unknown action"), std::string::npos);
    ASSERT_TRUE(gateway.sink.wait_frames(4));
    EXPECT_EQ(gateway.core.stats().refresh.count, 2u);
}

TEST(GatewayNavigationReset, APostNamingSceneToRoomStartsNavigationOver) {
    Remote remote(0);
    auto j = test::cave_json();
    j["remote"] = {{"role", "connect"}, {"address", "127.0.0.1:" + std::to_string(remote.port())}, {"reconnect_ms", {50, 200}}};
    j["views"] = {{"scale", 0.05}, {"refresh", false}};
    // A flight long enough that a slow start (a sanitizer's) still ticks in it: each tick flies at most 0.1 s.
    j["interaction"] = nlohmann::json::parse(R"({"script": {"repeat": false, "steps": [{"for_s": 2, "axes": [0, 1]}, {"for_s": 100}]}})");
    Gateway gateway(test::valid_config(j));
    ASSERT_TRUE(gateway.sink.wait_frames(1));
    // Until the script's flight is over: two ticks in a row with the scene where the flight left it.
    std::optional<cluster::PoseTick> before;  // a wake-up may show the same tick again: ticks are told apart by number
    ASSERT_TRUE(gateway.sink.wait_tick([&](const cluster::PoseTick& t) {
        const bool still = before && before->tick != t.tick && before->model[14] == t.model[14] && t.model[14] > 0.05;
        if (!before || before->tick != t.tick) before = t;
        return still;
    })) << "flown for 2 s at 1 m/s, the scene came nearer and stayed";
    auto posted = running_settings_of(gateway.config);  // the same scene.to_room, named
    posted.named = {"/scene", "/scene/to_room"};
    std::promise<std::string> changed;
    asio::post(gateway.io, [&] { changed.set_value(gateway.core.apply_settings(posted)); });
    EXPECT_EQ(changed.get_future().get(), "navigation reset");
    EXPECT_TRUE(gateway.sink.wait_tick([](const cluster::PoseTick& t) { return t.model[14] == 0; }))
        << "N is the identity again, and the nodes draw it so";
}
