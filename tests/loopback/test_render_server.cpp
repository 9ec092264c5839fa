// The render server over real loopback sockets, against a client of the
// tests' own: analytic depth in both conventions and depth ranges at far/near
// 1e6, exact background, lighting that follows the normal, request spoiling,
// codec switches at the next frame, variants, bounds, a refused second client,
// and a bad request answered with its ERROR while the next client is served.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <filesystem>
#include <future>
#include <span>
#include <mutex>
#include <thread>

#include "common/math/camera.hpp"
#include "tests/support/protocol_samples.hpp"
#include "tests/support/raw_peer.hpp"
#include "tests/support/server_fixture.hpp"
#include "tests/support/test_client.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/frame_decoder.hpp"
#include "protocol/endpoint.hpp"
#include "protocol/message_codec.hpp"
#include "protocol/stream_decoder.hpp"
#include "remote/server/render_server.hpp"
#include "remote/server/scene_renderer.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::remote;
using hrr::test::TestClient;
using hrr::test::Frame;
using hrr::test::ServerFixture;
using hrr::test::centred_view;
using hrr::test::quad;
namespace asio = boost::asio;
using namespace std::chrono_literals;


TEST_F(ServerFixture, DepthIsAnalyticInBothConventionsAndRangesAtFarOverNear1e6) {
    const double n = 0.01, f = 1e4;
    ViewRequest r{1, 0, -1, {}};
    r.views.push_back(centred_view(0, 64, DepthConvention::standard, DepthRange::minus_one_to_one, n, f));
    r.views.push_back(centred_view(1, 64, DepthConvention::standard, DepthRange::zero_to_one, n, f));
    r.views.push_back(centred_view(2, 64, DepthConvention::reversed, DepthRange::zero_to_one, n, f));
    TestClient client(io, port(), {Variant{"near", false}, Variant{"tilted", false}, r});
    ASSERT_TRUE(client.wait_frames(1));
    const Frame frame = client.frames().front();
    const double standard = test::gl_window_depth(8, n, f);
    for (const auto& [id, images] : frame.images) {
        const auto& depth = images.second;
        const bool reversed = id == 2;
        for (std::size_t i = 0; i < depth.size(); ++i)
            ASSERT_NEAR(depth.data()[i], reversed ? 1.0 - standard : standard, 2e-6) << "view " << id;
    }
}

TEST_F(ServerFixture, BackgroundIsExactlyFarAndColouredAsAnnounced) {
    ViewSpec v = centred_view(0, 64, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    v.view = math::translation(200, 0, 0);  // looking past everything
    ViewSpec reversed = centred_view(1, 64, DepthConvention::reversed, DepthRange::zero_to_one, 0.1, 100);
    reversed.view = v.view;
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {v, reversed}}});
    ASSERT_TRUE(client.wait_frames(1));
    const Frame frame = client.frames().front();
    EXPECT_EQ(frame.begin.views[0].background, (std::array<float, 4>{0.2f, 0.4f, 0.6f, 1.0f}));
    for (std::size_t i = 0; i < 64 * 64; ++i) {
        ASSERT_EQ(frame.images.at(0).second.data()[i], 1.0f);
        ASSERT_EQ(frame.images.at(1).second.data()[i], 0.0f);
        ASSERT_EQ(frame.images.at(0).first.data()[i], (Rgba8{51, 102, 153, 255}));
    }
}

TEST_F(ServerFixture, ColourFollowsTheLitNormal) {
    Light white;
    white.enabled = true;
    white.position = {0, 0, 1, 0};
    white.diffuse = {1, 1, 1, 1};  // no ambient, no specular: colour = kd · (n · l)
    const ViewSpec facing = centred_view(0, 32, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    TestClient client(io, port(), {Lights{{white}}, Variant{"far", false}, Variant{"tilted", false}, ViewRequest{1, 0, 0, {facing}}});
    ASSERT_TRUE(client.wait_frames(1));
    client.send(ViewRequest{2, 0, 1, {facing}});  // only now: sent at once, it could spoil the first
    ASSERT_TRUE(client.wait_frames(2));
    const auto frames = client.frames();
    ASSERT_EQ(frames[1].begin.timestep, 1);
    const Rgba8 straight = frames[0].images.at(0).first.at(16, 16);
    const Rgba8 turned = frames[1].images.at(0).first.at(16, 16);
    // Lambert with the headlight along the view axis: turning the part by 60° halves n · l.
    for (auto [a, b] : {std::pair{straight.r, turned.r}, {straight.g, turned.g}, {straight.b, turned.b}}) {
        ASSERT_GT(a, 60);
        EXPECT_NEAR(double(b) / a, std::cos(M_PI / 3), 0.02);
    }
    // The turned part's depth is the plane's, no longer constant: left and right differ.
    EXPECT_NE(frames[1].images.at(0).second.at(12, 16), frames[1].images.at(0).second.at(20, 16));
}

TEST_F(ServerFixture, SpoilingAnswersTheNewestRequest) {
    ViewSpec big = centred_view(0, 1024, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    std::vector<Message> burst;
    for (std::uint64_t id = 1; id <= 6; ++id) burst.push_back(ViewRequest{id, id * 1000, -1, {big}});
    TestClient client(io, port(), burst);
    ASSERT_TRUE(client.wait_frames(1));
    // Frames arrive until the newest request is answered.
    for (int tries = 0; tries < 6 && client.frames().back().begin.request_id != 6; ++tries) client.wait_frames(client.frames().size() + 1);
    const auto frames = client.frames();
    EXPECT_EQ(frames.back().begin.request_id, 6u);
    EXPECT_EQ(frames.back().begin.client_time_ns, 6000u) << "client_time_ns is echoed";
    EXPECT_LT(frames.size(), 6u) << "requests not started were dropped";
    for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].begin.request_id, frames[i - 1].begin.request_id);
    EXPECT_GE(server->counters().requests_spoiled, 1u);
}

TEST_F(ServerFixture, CodecSettingsTakeEffectAtTheNextFrame) {
    const ViewSpec v = centred_view(0, 96, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {v}}});
    ASSERT_TRUE(client.wait_frames(1));
    const Frame first = client.frames()[0];  // a copy: a range-for over a temporary's member would dangle
    for (const Tile& t : first.tiles) EXPECT_TRUE(t.codec == Codec::rgba8 || t.codec == Codec::f32) << to_string(t.codec);
    CodecSettings s;
    s.color_codec = Codec::jpeg;
    s.depth_codec = Codec::quant24;
    s.depth_entropy = Entropy::lz4;
    s.tile_size = 64;
    s.tile_flags_allowed = tile_flag::background;
    client.send(s);
    client.send(ViewRequest{2, 0, -1, {v}});
    ASSERT_TRUE(client.wait_frames(2));
    const Frame second = client.frames()[1];
    EXPECT_EQ(second.begin.views[0].tiles_x, 2);  // 96 / 64
    for (const Tile& t : second.tiles) {
        if (t.tile_flags) continue;
        EXPECT_EQ(t.codec, t.layer == Layer::color ? Codec::jpeg : Codec::quant24);
    }
    EXPECT_GT(second.end.render_ms, 0.0f);
    EXPECT_GT(second.end.encode_ms, 0.0f);
}

TEST_F(ServerFixture, VariantsHideParts) {
    const ViewSpec v = centred_view(0, 32, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    TestClient client(io, port(), {Variant{"tilted", false}, ViewRequest{1, 0, -1, {v}}});
    ASSERT_TRUE(client.wait_frames(1));
    EXPECT_NEAR(client.frames()[0].images.at(0).second.at(16, 16), test::gl_window_depth(4, 0.1, 100), 1e-6);
    client.send(Variant{"near", false});
    client.send(ViewRequest{2, 0, -1, {v}});
    ASSERT_TRUE(client.wait_frames(2));
    EXPECT_NEAR(client.frames()[1].images.at(0).second.at(16, 16), test::gl_window_depth(8, 0.1, 100), 1e-6);
    const auto info = client.wait_for<VariantInfo>();
    ASSERT_TRUE(info);
}

TEST_F(ServerFixture, BoundsAndAnimationAreAnswered) {
    TestClient client(io, port(), {BoundsRequest{}, Animation{5}});
    const auto bounds = client.wait_for<Bounds>();
    ASSERT_TRUE(bounds);
    EXPECT_NEAR(bounds->center[2], -6.0, 0.5);  // between the quads at -4 and -8 (the tilted one reaches a little further)
    EXPECT_GT(bounds->radius, 50.0);
    // The reply to ANIMATION{5} (the first ANIMATION_INFO came with the handshake, at 0).
    const auto animation = client.wait_for<AnimationInfo>([](const AnimationInfo& a) { return a.current != 0; });
    ASSERT_TRUE(animation);
    EXPECT_EQ(animation->timestep_count, 2u);
    EXPECT_EQ(animation->current, 1) << "asked for 5 of 2 timesteps: the last one";
}

TEST_F(ServerFixture, ASecondDisplaySystemIsRefused) {
    TestClient first(io, port(), {BoundsRequest{}});
    ASSERT_TRUE(first.wait_for<Bounds>());
    TestClient second(io, port(), {});
    const auto why = second.wait_closed();
    ASSERT_TRUE(why && why->error);
    EXPECT_EQ(why->error->code, ErrorCode::shutting_down);
    EXPECT_TRUE(why->sent_by_peer);
}

TEST_F(ServerFixture, BadRequestGetsItsErrorAndTheNextClientIsServed) {
    {
        // A singular projection, written by hand: our own encoder would refuse to send it.
        test::RawPeer raw(io, port());
        raw.hello();
        std::vector<std::uint8_t> request;
        encode_message(ViewRequest{1, 0, -1, {centred_view(0, 8, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 10)}}, 1, request);
        for (std::size_t i = 0; i < 128; ++i) request[header_size + 22 + 12 + 256 + i] = 0;  // projection := 0
        raw.send_bytes(request);
        const auto error = raw.read_error();
        ASSERT_TRUE(error);
        EXPECT_EQ(error->code, ErrorCode::value_out_of_range);
    }
    TestClient next(io, port(), {ViewRequest{1, 0, -1, {centred_view(0, 16, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100)}}});
    EXPECT_TRUE(next.wait_frames(1));
}

// The Done-when of the render server: the motorbike, served to a client over
// loopback, with every message of PROTOCOL.md on the wire (ERROR: the test above).
TEST(RenderServerMotorbike, EveryMessageOverLoopback) {
    const char* bike = "/usr/share/doc/openfoam-examples/examples/resources/geometry/motorBike.obj.gz";
    if (!std::filesystem::exists(bike)) GTEST_SKIP() << "openfoam-examples is not installed";
    asio::io_context io;
    auto guard = asio::make_work_guard(io);
    ThreadPool pool(2);
    std::string description;
    auto scene = make_scene({}, pool, &description);
    ASSERT_NE(description.find("331653 triangles"), std::string::npos) << description;
    RenderServer server(*scene, ServerOptions{});
    auto listener = std::make_shared<Listener>(io, HostPort{"127.0.0.1", 0}, [&](asio::ip::tcp::socket s) { server.serve(std::move(s), true, nullptr); });
    listener->start();
    std::thread io_thread([&] { io.run(); });
    {
        const SceneInfo info = scene->scene_info();
        ViewSpec v;
        v.width = 320;
        v.height = 240;
        v.view = math::look_at({info.center[0] - 3 * info.radius, info.center[1], info.center[2]}, info.center, {0, 0, 1});
        v.projection = math::perspective(40, 320.0 / 240, 0.01, 100);
        CodecSettings s;
        s.color_codec = Codec::jpeg;
        s.depth_codec = Codec::quant24;
        s.depth_entropy = Entropy::zstd;
        s.tile_flags_allowed = tile_flag::all;
        Light l;
        l.enabled = true;
        l.position = {0, 0, 1, 0};
        l.diffuse = {1, 1, 1, 1};
        TestClient client(io, listener->port(),
                          {s, Lights{{l}}, Animation{3}, Variant{info.variants.front().first, false}, BoundsRequest{}, ViewRequest{1, 0, -1, {v}}},
                          {.ping = 20ms, .max_payload = default_max_payload, .tls = nullptr});
        ASSERT_TRUE(client.wait_frames(1));
        client.send(ViewRequest{2, 0, 4, {v}});
        ASSERT_TRUE(client.wait_frames(2));
        ASSERT_TRUE(client.wait_for<Bounds>());
        ASSERT_TRUE(client.wait_for<AnimationInfo>([](const AnimationInfo& a) { return a.current == 3; }));
        ASSERT_TRUE(client.wait_for<VariantInfo>([](const VariantInfo& vi) { return !vi.visible; }));
        const auto frames = client.frames();
        EXPECT_EQ(frames[0].begin.timestep, 3);
        EXPECT_EQ(frames[1].begin.timestep, 4);
        std::size_t surface = 0;
        for (float d : std::span(frames[1].images.at(0).second.data(), 320 * 240)) surface += d != 1.0f;
        EXPECT_GT(surface, 320u * 240 / 20) << "the motorbike is in view";
        // PING/PONG: the first PING left with the handshake, so two frames later its PONG is back.
        EXPECT_TRUE(client.counters().last_rtt);
    }  // the client says BYE here
    server.stop();
    asio::post(io, [&] { listener->stop(); });
    guard.reset();
    io_thread.join();
}

TEST_F(ServerFixture, FrameBeginSaysTheTimestepActuallyRendered) {
    const ViewSpec v = centred_view(0, 16, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    TestClient client(io, port(), {ViewRequest{1, 0, 7, {v}}});  // the scene has 2 timesteps
    ASSERT_TRUE(client.wait_frames(1));
    EXPECT_EQ(client.frames()[0].begin.timestep, 1) << "asked for 7 of 2: rendered, and announced, the last";
}

namespace {
// The point in view coordinates that pixel (x, y) of a standard, [-1, 1] view shows at window depth d.
math::Vec4 unproject(const ViewSpec& v, int x, int y, float d) {
    const auto inverse = math::inverse(v.projection);
    const double nx = 2.0 * (x + 0.5) / v.width - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / v.height;
    const math::Vec4 p = math::transform(*inverse, {nx, ny, 2.0 * d - 1.0, 1.0});
    return {p[0] / p[3], p[1] / p[3], p[2] / p[3], 1.0};
}
}  // namespace

TEST_F(ServerFixture, ParametersComeRightAfterHelloAndEachChangeIsConfirmed) {
    const ViewSpec v = centred_view(0, 32, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {v}}});
    const auto announced = client.wait_for<ParameterInfo>();
    ASSERT_TRUE(announced);
    EXPECT_EQ(announced->name, "clip_plane");
    EXPECT_EQ(announced->kind, ParameterKind::plane);
    EXPECT_EQ(announced->value, (ParameterValue{0, 0, 0, 0})) << "no plane at first";
    ASSERT_TRUE(client.wait_frames(1));
    client.send(Parameter{announced->parameter_id, {0, 0, 1, 6}});
    client.send(ViewRequest{2, 0, -1, {v}});
    ASSERT_TRUE(client.wait_frames(2));
    const auto confirmed = client.wait_for<ParameterInfo>([](const ParameterInfo& p) { return p.value[3] == 6; });
    ASSERT_TRUE(confirmed) << "a changed value is announced again";
    const auto frames = client.frames();
    EXPECT_GT(frames[1].begin.modification_count, frames[0].begin.modification_count);
    // Everything nearer than z = -6 is cut: the centre shows the far quad.
    EXPECT_NEAR(frames[1].images.at(0).second.at(16, 16), test::gl_window_depth(8, 0.1, 100), 1e-6);
}

TEST_F(ServerFixture, TheClipPlaneLeavesNoSurfaceOnTheCutSide) {
    // Cuts the tilted part (z from -4.43 to -3.57) across, and the near quad (at z = -4) away.
    const ParameterValue plane{0, 0, 1, 4.1};
    ViewSpec v = centred_view(0, 128, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    v.projection = math::perspective(20, 1, 0.1, 100);
    TestClient client(io, port(), {});
    ASSERT_TRUE(client.wait_for<ParameterInfo>()) << "a PARAMETER may only name an announced id";
    client.send(Parameter{0, plane});
    client.send(ViewRequest{1, 0, -1, {v}});
    ASSERT_TRUE(client.wait_frames(1));
    const Frame frame = client.frames().front();
    const auto& depth = frame.images.at(0).second;
    std::size_t tilted_kept = 0, far_shown = 0;
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) {
            const float d = depth.at(x, y);
            if (d == 1.0f) continue;
            const math::Vec4 p = unproject(v, x, y, d);
            const double side = plane[0] * p[0] + plane[1] * p[1] + plane[2] * p[2] + plane[3];
            ASSERT_LE(side, 1e-4) << "a surface at (" << p[0] << ", " << p[1] << ", " << p[2] << ") is on the cut side, pixel " << x
                                  << "," << y;
            if (p[2] > -4.5 && p[2] < -4.1) ++tilted_kept;
            if (p[2] < -7.9) ++far_shown;
        }
    EXPECT_GT(tilted_kept, 50u) << "the part of the tilted quad behind the plane stays";
    EXPECT_GT(far_shown, 1000u) << "what the cut removed uncovers the far quad";
}

TEST_F(ServerFixture, AParameterTheServerNeverAnnouncedGetsError6) {
    // From a raw peer: our own session refuses to send a PARAMETER for an id that was not announced.
    test::RawPeer raw(io, port());
    raw.hello();
    raw.send(Parameter{7, {1, 0, 0, 0}});
    const auto error = raw.read_error();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::value_out_of_range);
    EXPECT_NE(error->text.find("did not announce"), std::string::npos) << error->text;
}

TEST_F(ServerFixture, LightsAreInRoomCoordinatesTheSameForEveryView) {
    Light along_z;
    along_z.enabled = true;
    along_z.position = {0, 0, 1, 0};
    along_z.diffuse = {1, 1, 1, 1};
    Light point = along_z;  // a point light beside the quad, in the room
    point.position = {2, 0, -2, 1};
    const ViewSpec straight = centred_view(0, 32, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
    ViewSpec aside = straight;  // a second eye, a metre to the right, looking at the same point
    aside.view_id = 1;
    aside.view = math::look_at({1, 0, 0}, {0, 0, -4}, {0, 1, 0});
    TestClient client(io, port(), {Variant{"tilted", false}, Variant{"far", false}, Lights{{along_z}}, ViewRequest{1, 0, 0, {straight}}});
    ASSERT_TRUE(client.wait_frames(1));
    client.send(Lights{{point}});
    client.send(ViewRequest{2, 0, 0, {straight, aside}});
    ASSERT_TRUE(client.wait_frames(2));
    const auto frames = client.frames();
    const Rgba8 full = frames[0].images.at(0).first.at(16, 16);  // n · l = 1
    const Rgba8 a = frames[1].images.at(0).first.at(16, 16);
    const Rgba8 b = frames[1].images.at(1).first.at(16, 16);
    // The quad's centre (0, 0, -4) sees the light at (2, 0, -2) under 45° from either eye: n · l = cos 45°.
    ASSERT_GT(full.g, 100);
    EXPECT_NEAR(double(a.g) / full.g, std::sqrt(0.5), 0.02);
    EXPECT_NEAR(double(b.g) / full.g, std::sqrt(0.5), 0.02) << "a light fixed to each view's eye would light this view otherwise";
    EXPECT_LE(std::abs(int(a.r) - int(b.r)) + std::abs(int(a.g) - int(b.g)) + std::abs(int(a.b) - int(b.b)), 3);
}
