// Every message type survives encode → decode with extreme field values.
#include <gtest/gtest.h>

#include <limits>

#include "common/math/camera.hpp"
#include "protocol/message_codec.hpp"
#include "protocol/message_validation.hpp"
#include "protocol/stream_decoder.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::protocol;
using namespace hrr::test;

namespace {

Message round_trip(const Message& m) {
    const auto bytes = encode(m, 0);
    StreamDecoder decoder;
    std::span<const std::uint8_t> input(bytes);
    auto step = decoder.decode(input);
    if (auto* e = std::get_if<ProtocolError>(&step)) ADD_FAILURE() << e->text;
    EXPECT_TRUE(input.empty());
    return std::get<Message>(step);
}

ViewSpec extreme_view(std::uint16_t id) {
    ViewSpec s;
    s.view_id = id;
    s.eye = Eye::right;
    s.depth_convention = DepthConvention::reversed;
    s.depth_range = DepthRange::zero_to_one;
    s.width = max_view_extent;
    s.height = 1;
    s.projection = hrr::math::perspective(90.0, 16384.0, 1e-6, 1e6);  // far/near = 1e12
    s.view = hrr::math::translation(1e12, -1e12, std::numeric_limits<double>::denorm_min());
    s.model = hrr::math::identity();
    s.model[0] = std::numeric_limits<double>::max() / 4;
    s.head = hrr::math::translation(-0.0, 1e-300, 1e300);
    return s;
}

}  // namespace

TEST(RoundTrip, HelloWithLongestSoftwareString) {
    Hello h{Role::server, 1, 65535, 0xffffffffu, UINT32_MAX, std::string(1024, 'x')};
    EXPECT_EQ(round_trip(h), Message(h));
}

TEST(RoundTrip, HelloWithMultibyteUtf8) {
    Hello h{Role::client, 1, 1, 0, min_max_payload, "Grüße, 渲染 🚀"};
    EXPECT_EQ(round_trip(h), Message(h));
}

TEST(RoundTrip, ErrorEveryCode) {
    for (std::uint16_t code = first_error_code; code <= last_error_code; ++code) {
        Error e{static_cast<ErrorCode>(code), "code " + std::to_string(code)};
        EXPECT_EQ(round_trip(e), Message(e));
    }
}

TEST(RoundTrip, PingPongByeExtremes) {
    EXPECT_EQ(round_trip(Ping{UINT64_MAX, 0}), Message(Ping{UINT64_MAX, 0}));
    EXPECT_EQ(round_trip(Pong{0, UINT64_MAX, UINT64_MAX}), Message(Pong{0, UINT64_MAX, UINT64_MAX}));
    EXPECT_EQ(round_trip(Bye{UINT16_MAX}), Message(Bye{UINT16_MAX}));
}

TEST(RoundTrip, ViewRequestWith64ExtremeViews) {
    ViewRequest r{UINT64_MAX, UINT64_MAX, std::numeric_limits<std::int32_t>::max(), {}};
    for (std::uint16_t i = 0; i < max_views; ++i) r.views.push_back(extreme_view(static_cast<std::uint16_t>(65535 - i)));
    EXPECT_EQ(round_trip(r), Message(r));
}

TEST(RoundTrip, CodecSettingsBounds) {
    for (std::uint16_t tile : {64, 1024}) {
        CodecSettings s;
        s.color_codec = Codec::rgba8;
        s.color_entropy = Entropy::zstd;
        s.jpeg_quality = tile == 64 ? 1 : 100;
        s.jpeg_subsampling = JpegSubsampling::s420;
        s.depth_codec = Codec::zfp;
        s.depth_entropy = Entropy::zstd;
        s.tile_flags_allowed = 0;
        s.zfp_parameter = -std::numeric_limits<double>::max();
        s.tile_size = tile;
        EXPECT_EQ(round_trip(s), Message(s));
    }
}

TEST(RoundTrip, EightLights) {
    Lights l;
    for (int i = 0; i < max_lights; ++i) {
        Light light;
        light.enabled = i % 2 == 0;
        light.position = {std::numeric_limits<float>::max(), -0.0f, std::numeric_limits<float>::denorm_min(), 1};
        light.spot_exponent = 128;
        light.spot_cutoff = 90;
        light.attenuation = {0, 0, std::numeric_limits<float>::max()};
        l.lights.push_back(light);
    }
    EXPECT_EQ(round_trip(l), Message(l));
    EXPECT_EQ(round_trip(Lights{}), Message(Lights{}));
}

TEST(RoundTrip, AnimationVariantBounds) {
    EXPECT_EQ(round_trip(Animation{-1}), Message(Animation{-1}));
    EXPECT_EQ(round_trip(Animation{INT32_MAX}), Message(Animation{INT32_MAX}));
    Variant v{std::string(1024, 'v'), true};
    EXPECT_EQ(round_trip(v), Message(v));
    EXPECT_EQ(round_trip(BoundsRequest{}), Message(BoundsRequest{}));
    Bounds b{{-1e308, 1e308, 0}, std::numeric_limits<double>::max(), UINT32_MAX};
    EXPECT_EQ(round_trip(b), Message(b));
    EXPECT_EQ(round_trip(Bounds{}), Message(Bounds{}));
}

TEST(RoundTrip, FrameBeginWith64Views) {
    FrameBegin f{UINT64_MAX, UINT64_MAX, UINT64_MAX, INT32_MAX, UINT32_MAX, {}};
    for (std::uint16_t i = 0; i < max_views; ++i)
        f.views.push_back(FrameView{extreme_view(i), {1, 0, 1, 0}, max_view_extent, 1});
    EXPECT_EQ(round_trip(f), Message(f));
}

TEST(RoundTrip, TilesOfEveryFixedSizeCodecAndFlags) {
    for (Codec codec : {Codec::rgba8, Codec::f32, Codec::u24, Codec::quant24, Codec::quant16}) {
        Tile t;
        t.frame_id = UINT64_MAX;
        t.view_id = UINT16_MAX;
        t.layer = codec == Codec::rgba8 ? Layer::color : Layer::depth;
        t.codec = codec;
        t.x = max_view_extent - 5;
        t.y = 0;
        t.w = 5;
        t.h = 3;
        t.raw_size = static_cast<std::uint32_t>(raw_size_limit(codec, t.w, t.h));
        t.data.resize(t.raw_size);
        for (std::size_t i = 0; i < t.data.size(); ++i) t.data[i] = static_cast<std::uint8_t>(i * 37);
        EXPECT_EQ(round_trip(t), Message(t)) << to_string(codec);
    }
    for (std::uint8_t flag : {tile_flag::background, tile_flag::unchanged}) {
        Tile t;
        t.layer = Layer::depth;
        t.codec = Codec::quant24;
        t.tile_flags = flag;
        t.w = 1024;
        t.h = 1024;
        EXPECT_EQ(round_trip(t), Message(t));
    }
    Tile compressed;
    compressed.layer = Layer::color;
    compressed.codec = Codec::jpeg;
    compressed.entropy = Entropy::zstd;
    compressed.jpeg_subsampling = JpegSubsampling::s422;
    compressed.w = compressed.h = 16;
    compressed.raw_size = 1;
    compressed.data = {0xff, 0xd8, 0xff};
    EXPECT_EQ(round_trip(compressed), Message(compressed));
}

TEST(RoundTrip, FrameEndAnimationInfoVariantInfo) {
    FrameEnd e{UINT64_MAX, UINT32_MAX, std::numeric_limits<float>::max(), 0, std::numeric_limits<float>::denorm_min()};
    EXPECT_EQ(round_trip(e), Message(e));
    EXPECT_EQ(round_trip(AnimationInfo{UINT32_MAX, INT32_MAX}), Message(AnimationInfo{UINT32_MAX, INT32_MAX}));
    EXPECT_EQ(round_trip(AnimationInfo{0, -1}), Message(AnimationInfo{0, -1}));
    EXPECT_EQ(round_trip(VariantInfo{"ü", false}), Message(VariantInfo{"ü", false}));
}
