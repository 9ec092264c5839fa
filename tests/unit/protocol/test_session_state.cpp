// The conversation rules, fed messages with no I/O: both the receiving side's
// verdict and the sending side's refusal to break them.
#include <gtest/gtest.h>

#include "protocol/session_state.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::protocol;
using namespace hrr::test;

namespace {

Hello hello(Role role, std::uint32_t caps = all_codecs_mask) { return Hello{role, 1, 1, caps, default_max_payload, "test"}; }

// A client's view of a conversation with HELLOs exchanged.
struct ClientSide : ::testing::Test {
    SessionState s{Role::client};
    void SetUp() override {
        ASSERT_FALSE(s.on_send(hello(Role::client)));
        ASSERT_FALSE(s.on_receive(hello(Role::server)));
    }
    void request(std::uint64_t id) { ASSERT_FALSE(s.on_send(ViewRequest{id, 0, -1, {simple_view(0, 64, 64)}})); }
    void begin(std::uint64_t frame, std::uint64_t request, std::uint16_t tiles = 2) {
        ASSERT_FALSE(s.on_receive(frame_for(frame, request, simple_view(0, 64, 64), tiles, tiles)));
    }
    std::optional<ErrorCode> receive(const Message& m) {
        auto e = s.on_receive(m);
        return e ? std::optional(e->code) : std::nullopt;
    }
};

Tile flagged(std::uint64_t frame, std::uint8_t flag, std::uint16_t x = 0) {
    Tile t;
    t.frame_id = frame;
    t.layer = Layer::depth;
    t.codec = Codec::quant24;
    t.tile_flags = flag;
    t.x = x;
    t.w = 32;
    t.h = 32;
    return t;
}

}  // namespace

TEST(Handshake, NothingBeforeHello) {
    SessionState s(Role::server);
    auto e = s.on_receive(ViewRequest{1, 0, -1, {simple_view(0, 8, 8)}});
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, ErrorCode::unexpected_message);
    SessionState self(Role::server);
    EXPECT_TRUE(self.on_send(Ping{}));  // nor may we send anything before our HELLO
}

TEST(Handshake, ErrorMayPrecedeHello) {
    SessionState s(Role::client);
    EXPECT_FALSE(s.on_receive(Error{ErrorCode::authentication_failed, "no"}));
    EXPECT_EQ(s.on_receive(Ping{})->code, ErrorCode::unexpected_message);  // nothing after ERROR
}

TEST(Handshake, SecondHelloAndSameRole) {
    SessionState s(Role::server);
    ASSERT_FALSE(s.on_send(hello(Role::server)));
    EXPECT_EQ(s.on_receive(hello(Role::server))->code, ErrorCode::unexpected_message);
    SessionState t(Role::server);
    ASSERT_FALSE(t.on_receive(hello(Role::client)));
    EXPECT_EQ(t.on_receive(hello(Role::client))->code, ErrorCode::unexpected_message);
}

TEST(Handshake, VersionRangeWithoutOneIs2) {
    SessionState s(Role::server);
    Hello h = hello(Role::client);
    h.min_version = 2;
    h.max_version = 5;
    EXPECT_EQ(s.on_receive(h)->code, ErrorCode::unsupported_version);
    SessionState t(Role::server);
    Hello wide = hello(Role::client);
    wide.max_version = 9;  // a newer peer that still speaks 1
    EXPECT_FALSE(t.on_receive(wide));
}

TEST_F(ClientSide, ServerMessagesFromTheClientRoleAreRefused) {
    SessionState server(Role::server);
    ASSERT_FALSE(server.on_send(hello(Role::server)));
    ASSERT_FALSE(server.on_receive(hello(Role::client)));
    EXPECT_EQ(server.on_receive(raw_color_tile(1, 0, 0, 0, 4, 4))->code, ErrorCode::unexpected_message);
    EXPECT_EQ(server.on_receive(Bounds{})->code, ErrorCode::unexpected_message);
    EXPECT_EQ(receive(ViewRequest{1, 0, -1, {simple_view(0, 8, 8)}}), ErrorCode::unexpected_message);
    EXPECT_TRUE(s.on_send(Bounds{}));  // a client never sends server messages either
}

TEST_F(ClientSide, RequestIdsStrictlyIncrease) {
    request(5);
    EXPECT_TRUE(s.on_send(ViewRequest{5, 0, -1, {simple_view(0, 8, 8)}}));
    SessionState server(Role::server);
    ASSERT_FALSE(server.on_send(hello(Role::server)));
    ASSERT_FALSE(server.on_receive(hello(Role::client)));
    ASSERT_FALSE(server.on_receive(ViewRequest{5, 0, -1, {simple_view(0, 8, 8)}}));
    EXPECT_EQ(server.on_receive(ViewRequest{4, 0, -1, {simple_view(0, 8, 8)}})->code, ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, CompleteFrame) {
    request(1);
    begin(1, 1);
    EXPECT_TRUE(s.in_frame());
    EXPECT_FALSE(receive(raw_color_tile(1, 0, 0, 0, 32, 32)));
    EXPECT_FALSE(receive(raw_color_tile(1, 0, 32, 32, 32, 32)));
    EXPECT_FALSE(receive(Bounds{}));  // control messages may interleave with tiles
    EXPECT_FALSE(receive(FrameEnd{1, 2, 1, 1, 1}));
    EXPECT_FALSE(s.in_frame());
}

TEST_F(ClientSide, TileOutsideAFrameIs7) { EXPECT_EQ(receive(raw_color_tile(1, 0, 0, 0, 4, 4)), ErrorCode::unexpected_message); }

TEST_F(ClientSide, FrameEndOutsideAFrameIs7) { EXPECT_EQ(receive(FrameEnd{1, 0, 0, 0, 0}), ErrorCode::unexpected_message); }

TEST_F(ClientSide, FramesNeverInterleave) {
    request(1);
    request(2);
    begin(1, 1);
    EXPECT_EQ(receive(frame_for(2, 2, simple_view(0, 64, 64), 1, 1)), ErrorCode::unexpected_message);
}

TEST_F(ClientSide, FrameIdsIncrease) {
    request(1);
    request(2);
    begin(5, 1);
    ASSERT_FALSE(receive(FrameEnd{5, 0, 0, 0, 0}));
    EXPECT_EQ(receive(frame_for(5, 2, simple_view(0, 64, 64), 1, 1)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, FrameMustAnswerASentRequestOnce) {
    request(3);
    EXPECT_EQ(receive(frame_for(1, 4, simple_view(0, 64, 64), 1, 1)), ErrorCode::value_out_of_range);
    begin(1, 3);
    ASSERT_FALSE(receive(FrameEnd{1, 0, 0, 0, 0}));
    EXPECT_EQ(receive(frame_for(2, 3, simple_view(0, 64, 64), 1, 1)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, TileOfAnotherFrameOrViewIs6) {
    request(1);
    begin(1, 1);
    EXPECT_EQ(receive(raw_color_tile(2, 0, 0, 0, 4, 4)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, TileOfUnknownViewIs6) {
    request(1);
    begin(1, 1);
    EXPECT_EQ(receive(raw_color_tile(1, 9, 0, 0, 4, 4)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, TileOutsideItsViewIs6) {
    request(1);
    begin(1, 1);
    EXPECT_EQ(receive(raw_color_tile(1, 0, 60, 0, 5, 4)), ErrorCode::value_out_of_range);
    EXPECT_FALSE(receive(raw_color_tile(1, 0, 60, 60, 4, 4)));  // the last pixel is inside
}

TEST_F(ClientSide, WrongTileCountAtFrameEndIs6) {
    request(1);
    begin(1, 1);
    ASSERT_FALSE(receive(raw_color_tile(1, 0, 0, 0, 4, 4)));
    EXPECT_EQ(receive(FrameEnd{1, 2, 0, 0, 0}), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, FrameEndOfAnotherFrameIs6) {
    request(1);
    begin(1, 1);
    EXPECT_EQ(receive(FrameEnd{2, 0, 0, 0, 0}), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, RepeatedTileIs6) {
    request(1);
    begin(1, 1);
    ASSERT_FALSE(receive(raw_color_tile(1, 0, 0, 0, 4, 4)));
    EXPECT_EQ(receive(raw_color_tile(1, 0, 0, 0, 4, 4)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, MoreTilesThanTheGridsHoldIs6) {
    request(1);
    begin(1, 1, 1);  // one cell: at most a colour and a depth tile
    ASSERT_FALSE(receive(raw_color_tile(1, 0, 0, 0, 4, 4)));
    ASSERT_FALSE(receive(raw_color_tile(1, 0, 4, 0, 4, 4)));
    EXPECT_EQ(receive(raw_color_tile(1, 0, 8, 0, 4, 4)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, FlagsOnlyOnceAllowed) {
    request(1);
    begin(1, 1);
    EXPECT_EQ(receive(flagged(1, tile_flag::background)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, FlagsFollowTheSettingsInForce) {
    CodecSettings allow_background;
    allow_background.tile_flags_allowed = tile_flag::background;
    ASSERT_FALSE(s.on_send(allow_background));
    request(1);
    begin(1, 1);
    EXPECT_FALSE(receive(flagged(1, tile_flag::background)));
    EXPECT_EQ(receive(flagged(1, tile_flag::unchanged, 32)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, SettingsSentAfterARequestMayApplyToIt) {
    request(1);
    CodecSettings allow_all;
    allow_all.tile_flags_allowed = tile_flag::all;
    ASSERT_FALSE(s.on_send(allow_all));
    request(2);
    CodecSettings allow_none;
    ASSERT_FALSE(s.on_send(allow_none));
    request(3);
    // Request 1 was sent before both: either may apply, so their union does.
    begin(1, 1);
    EXPECT_FALSE(receive(flagged(1, tile_flag::unchanged)));
    ASSERT_FALSE(receive(FrameEnd{1, 1, 0, 0, 0}));
    // Request 3 came after the last settings: nothing is allowed.
    begin(2, 3);
    EXPECT_EQ(receive(flagged(2, tile_flag::unchanged)), ErrorCode::value_out_of_range);
}

TEST_F(ClientSide, FlagHistoryStaysBoundedAndExact) {
    // A client that changes its settings between every request while the server answers none.
    CodecSettings allow_background, allow_unchanged, allow_none;
    allow_background.tile_flags_allowed = tile_flag::background;
    allow_unchanged.tile_flags_allowed = tile_flag::unchanged;
    for (std::uint64_t id = 1; id <= 3000; ++id) {
        request(id);
        const CodecSettings& s3 = id % 3 == 0 ? allow_background : id % 3 == 1 ? allow_unchanged : allow_none;
        ASSERT_FALSE(s.on_send(s3));
        ASSERT_LE(s.flag_policy_count(), 3u) << "after request " << id;
    }
    request(3001);
    // Request 2999 went out under "unchanged"; "none" and "background" followed it: either flag may apply.
    begin(1, 2999);
    EXPECT_FALSE(receive(flagged(1, tile_flag::background)));
    EXPECT_FALSE(receive(flagged(1, tile_flag::unchanged, 32)));
    ASSERT_FALSE(receive(FrameEnd{1, 2, 0, 0, 0}));
    // Request 3001 went out under the last settings, "background", and nothing followed.
    begin(2, 3001);
    EXPECT_FALSE(receive(flagged(2, tile_flag::background)));
    EXPECT_EQ(receive(flagged(2, tile_flag::unchanged, 32)), ErrorCode::value_out_of_range);
}

TEST(Codecs, TileCodecTheClientCannotDecodeIs8) {
    SessionState s(Role::client);
    ASSERT_FALSE(s.on_send(hello(Role::client, 1u << static_cast<unsigned>(Codec::jpeg))));
    ASSERT_FALSE(s.on_receive(hello(Role::server)));
    ASSERT_FALSE(s.on_send(ViewRequest{1, 0, -1, {simple_view(0, 64, 64)}}));
    ASSERT_FALSE(s.on_receive(frame_for(1, 1, simple_view(0, 64, 64), 1, 1)));
    EXPECT_EQ(s.on_receive(raw_color_tile(1, 0, 0, 0, 4, 4))->code, ErrorCode::codec_unsupported);
}

TEST(Codecs, SettingsTheServerCannotEncodeIs8) {
    SessionState s(Role::server);
    ASSERT_FALSE(s.on_send(hello(Role::server, 0b0000101)));  // RGBA8 and F32 only
    ASSERT_FALSE(s.on_receive(hello(Role::client)));
    CodecSettings jpeg;
    jpeg.color_codec = Codec::jpeg;
    EXPECT_EQ(s.on_receive(jpeg)->code, ErrorCode::codec_unsupported);
}

TEST_F(ClientSide, NothingAfterBye) {
    ASSERT_FALSE(receive(Bye{0}));
    EXPECT_EQ(receive(Ping{}), ErrorCode::unexpected_message);
}

TEST(SendSide, ServerCannotSendATileOutsideItsFrame) {
    SessionState s(Role::server);
    ASSERT_FALSE(s.on_send(hello(Role::server)));
    ASSERT_FALSE(s.on_receive(hello(Role::client)));
    EXPECT_EQ(s.on_send(raw_color_tile(1, 0, 0, 0, 4, 4))->code, ErrorCode::unexpected_message);
    EXPECT_EQ(s.on_send(frame_for(1, 1, simple_view(0, 8, 8), 1, 1))->code, ErrorCode::value_out_of_range);  // no request yet
}

namespace {
// A server and a client that have exchanged HELLOs, the server having announced two parameters.
struct Parameters : ::testing::Test {
    SessionState server{Role::server};
    SessionState client{Role::client};
    const ParameterInfo plane{0, 2, ParameterKind::plane, 0, 0, {0, 0, 0, 0}, "clip_plane", "Clip plane", ""};
    const ParameterInfo level{1, 2, ParameterKind::integer, 0, 10, {3, 0, 0, 0}, "level", "Level", ""};
    void SetUp() override {
        ASSERT_FALSE(server.on_send(hello(Role::server)));
        ASSERT_FALSE(client.on_send(hello(Role::client)));
        ASSERT_FALSE(server.on_receive(hello(Role::client)));
        ASSERT_FALSE(client.on_receive(hello(Role::server)));
        for (const auto& info : {plane, level}) {
            ASSERT_FALSE(server.on_send(info));
            ASSERT_FALSE(client.on_receive(info));
        }
    }
};
}  // namespace

TEST_F(Parameters, BothSidesJudgeAParameterByWhatWasAnnounced) {
    const Parameter cut{0, {0, 0, 1, -0.5}};
    EXPECT_FALSE(client.on_send(cut));
    EXPECT_FALSE(server.on_receive(cut));
    for (const Parameter& bad : {Parameter{2, {0, 0, 0, 0}}, Parameter{1, {11, 0, 0, 0}}, Parameter{0, {0, 0, 2, 0}}}) {
        EXPECT_EQ(client.on_send(bad)->code, ErrorCode::value_out_of_range) << bad.parameter_id;
        EXPECT_EQ(server.on_receive(bad)->code, ErrorCode::value_out_of_range) << bad.parameter_id;
    }
    ASSERT_NE(client.announced_parameter(1), nullptr);
    EXPECT_EQ(client.announced_parameter(1)->value[0], 3);
    EXPECT_EQ(client.announced_parameter(2), nullptr);
}

TEST_F(Parameters, AnnouncementsNeverChangeWithinAConnection) {
    ParameterInfo new_value = level;
    new_value.value = {7, 0, 0, 0};
    EXPECT_FALSE(client.on_receive(new_value)) << "a value changes: the server confirms it";
    EXPECT_EQ(client.announced_parameter(1)->value[0], 7);
    ParameterInfo wider = level;
    wider.max = 20;
    EXPECT_EQ(client.on_receive(wider)->code, ErrorCode::value_out_of_range);
}

TEST_F(Parameters, CountAndNamesStayConsistent) {
    ParameterInfo recounted = level;
    recounted.parameter_count = 3;
    EXPECT_EQ(client.on_receive(recounted)->code, ErrorCode::value_out_of_range);
    SessionState fresh(Role::client);
    ASSERT_FALSE(fresh.on_send(hello(Role::client)));
    ASSERT_FALSE(fresh.on_receive(hello(Role::server)));
    ASSERT_FALSE(fresh.on_receive(plane));
    ParameterInfo same_name = level;
    same_name.name = "clip_plane";
    EXPECT_EQ(fresh.on_receive(same_name)->code, ErrorCode::value_out_of_range);
    EXPECT_EQ(fresh.on_send(Parameter{1, {0, 0, 0, 0}})->code, ErrorCode::value_out_of_range) << "id 1 was never announced";
}
