// The frame encoder and decoder together: tiling, parallel encode, BACKGROUND
// and UNCHANGED left out exactly where allowed and correct, and a decoder
// whose buffers end up holding what the encoder saw.
#include <gtest/gtest.h>

#include <cmath>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/frame_decoder.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "protocol/message_validation.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;

namespace {

constexpr Rgba8 background_color{10, 20, 30, 255};

struct Scene {
    Image<Rgba8> color;
    Image<float> depth;
};

// A sphere in the middle third, background elsewhere; `shift` moves a highlight.
Scene scene(int w, int h, DepthConvention c, int shift = 0) {
    Scene s{Image<Rgba8>(w, h, background_color), Image<float>(w, h, far_depth(c))};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = (x - w / 2.0) / (h / 3.0), dy = (y - h / 2.0) / (h / 3.0), r2 = dx * dx + dy * dy;
            if (r2 >= 1) continue;
            const float d = static_cast<float>(0.4 - 0.1 * std::sqrt(1 - r2));
            s.depth.at(x, y) = c == DepthConvention::standard ? d : 1 - d;
            s.color.at(x, y) = Rgba8{std::uint8_t(128 + 100 * dx), std::uint8_t(128 + 100 * dy),
                                     std::uint8_t(x == w / 2 + shift ? 255 : 90), 255};
        }
    return s;
}

CodecSettings jpeg_quant(std::uint8_t flags) {
    CodecSettings s;
    s.color_codec = Codec::jpeg;
    s.jpeg_quality = 95;
    s.depth_codec = Codec::quant24;
    s.depth_entropy = Entropy::lz4;
    s.tile_flags_allowed = flags;
    s.tile_size = 64;
    return s;
}

struct Decoded {
    Image<Rgba8> color;
    Image<float> depth;
    ViewTarget target;
    Decoded(int w, int h, DepthConvention c)
        : color(w, h, Rgba8{1, 2, 3, 4}), depth(w, h, -1.0f), target{color.view(), depth.view(), c, background_color} {}
};

std::optional<ProtocolError> decode(ThreadPool& pool, const std::vector<Tile>& tiles, Decoded& d) {
    return decode_tiles(pool, tiles, [&](std::uint16_t id) { return id == 5 ? &d.target : nullptr; });
}

}  // namespace

TEST(FrameEncoder, TilesCoverTheViewAndAreProtocolValid) {
    ThreadPool pool(2);
    FrameEncoder encoder(pool);
    encoder.set_settings(jpeg_quant(0));
    auto view = test::simple_view(5, 1000, 700);
    const auto s = scene(1000, 700, DepthConvention::standard);
    FrameEncodeStats stats;
    const auto tiles = encoder.encode_view(9, view, s.color.view(), s.depth.view(), background_color, &stats);
    const auto g = encoder.grid(view);
    EXPECT_EQ(g.tiles_x, 16);  // 1000 / 64 → 15 full tiles and one of 40 pixels
    EXPECT_EQ(g.tiles_y, 11);
    ASSERT_EQ(tiles.size(), 2u * g.tiles_x * g.tiles_y);
    std::uint64_t covered = 0;
    for (const Tile& t : tiles) {
        EXPECT_FALSE(validate(Message(t))) << validate(Message(t))->text;
        EXPECT_EQ(t.frame_id, 9u);
        EXPECT_EQ(t.tile_flags, 0) << "no flag was allowed";
        covered += std::uint64_t(t.w) * t.h;
    }
    EXPECT_EQ(covered, 2u * 1000 * 700);
    EXPECT_EQ(stats.tiles, tiles.size());
    EXPECT_LT(stats.encoded_bytes, stats.raw_bytes);
}

TEST(FrameEncoder, RoundTripThroughTheDecoder) {
    ThreadPool pool(2);
    for (auto c : {DepthConvention::standard, DepthConvention::reversed}) {
        FrameEncoder encoder(pool);
        encoder.set_settings(jpeg_quant(tile_flag::background));
        auto view = test::simple_view(5, 320, 240);
        view.depth_convention = c;
        const auto s = scene(320, 240, c);
        const auto tiles = encoder.encode_view(1, view, s.color.view(), s.depth.view(), background_color);
        Decoded d(320, 240, c);
        ASSERT_FALSE(decode(pool, tiles, d));
        for (int y = 0; y < 240; ++y)
            for (int x = 0; x < 320; ++x) {
                ASSERT_EQ(is_background(s.depth.at(x, y), c), d.depth.at(x, y) == far_depth(c)) << x << "," << y;
                ASSERT_LE(std::abs(d.depth.at(x, y) - s.depth.at(x, y)), 0.01f);
                ASSERT_NEAR(d.color.at(x, y).g, s.color.at(x, y).g, 12) << x << "," << y;
            }
    }
}

TEST(FrameEncoder, BackgroundTilesAreLeftOutOnlyWhenAllowed) {
    ThreadPool pool(2);
    FrameEncoder encoder(pool);
    auto view = test::simple_view(5, 640, 480);
    const auto s = scene(640, 480, DepthConvention::standard);
    FrameEncodeStats with, without;
    encoder.set_settings(jpeg_quant(tile_flag::background));
    const auto tiles = encoder.encode_view(1, view, s.color.view(), s.depth.view(), background_color, &with);
    encoder.set_settings(jpeg_quant(0));
    encoder.encode_view(2, view, s.color.view(), s.depth.view(), background_color, &without);
    EXPECT_GT(with.background_tiles, with.tiles / 3);  // the sphere fills the middle third
    EXPECT_EQ(without.background_tiles, 0u);
    EXPECT_LT(with.encoded_bytes, without.encoded_bytes);
    for (const Tile& t : tiles)
        if (t.tile_flags == tile_flag::background) {
            EXPECT_TRUE(t.data.empty());
            EXPECT_EQ(t.raw_size, 0u);
        }
}

TEST(FrameEncoder, UnchangedTilesAreLeftOutAndTheDecoderKeepsThem) {
    ThreadPool pool(2);
    FrameEncoder encoder(pool);
    encoder.set_settings(jpeg_quant(tile_flag::all));
    auto view = test::simple_view(5, 320, 256);
    Decoded d(320, 256, DepthConvention::standard);
    const auto first = scene(320, 256, DepthConvention::standard);
    FrameEncodeStats stats;
    ASSERT_FALSE(decode(pool, encoder.encode_view(1, view, first.color.view(), first.depth.view(), background_color, &stats), d));
    EXPECT_EQ(stats.unchanged_tiles, 0u);
    const Image<Rgba8> first_color = d.color;
    const Image<float> first_depth = d.depth;

    // The same picture again: every tile that is not background is unchanged.
    const auto again = encoder.encode_view(2, view, first.color.view(), first.depth.view(), background_color, &stats);
    EXPECT_EQ(stats.unchanged_tiles + stats.background_tiles, stats.tiles);
    EXPECT_GT(stats.unchanged_tiles, 0u);
    EXPECT_EQ(stats.encoded_bytes, 0u);
    ASSERT_FALSE(decode(pool, again, d));
    for (std::size_t i = 0; i < d.color.size(); ++i) {
        ASSERT_EQ(d.color.data()[i], first_color.data()[i]);
        ASSERT_EQ(d.depth.data()[i], first_depth.data()[i]);
    }

    // One column of the colour changes: only the colour tiles it crosses are sent.
    const auto moved = scene(320, 256, DepthConvention::standard, 3);
    const auto third = encoder.encode_view(3, view, moved.color.view(), moved.depth.view(), background_color, &stats);
    int colour_sent = 0, depth_sent = 0;
    for (const Tile& t : third)
        if (t.tile_flags == 0) (t.layer == Layer::color ? colour_sent : depth_sent)++;
    EXPECT_EQ(depth_sent, 0);
    EXPECT_GE(colour_sent, 2);  // the old and the new highlight column share a tile column, several rows
    EXPECT_LE(colour_sent, 4);
    ASSERT_FALSE(decode(pool, third, d));
    Decoded fresh(320, 256, DepthConvention::standard);
    FrameEncoder reference(pool);
    reference.set_settings(jpeg_quant(tile_flag::all));
    ASSERT_FALSE(decode(pool, reference.encode_view(1, view, moved.color.view(), moved.depth.view(), background_color), fresh));
    for (std::size_t i = 0; i < d.color.size(); ++i) ASSERT_EQ(d.color.data()[i], fresh.color.data()[i]) << i;
}

TEST(FrameEncoder, NoUnchangedAcrossAChangeOfViewSizeOrConvention) {
    ThreadPool pool(2);
    FrameEncoder encoder(pool);
    encoder.set_settings(jpeg_quant(tile_flag::unchanged));
    auto view = test::simple_view(5, 128, 128);
    const auto s = scene(128, 128, DepthConvention::standard);
    FrameEncodeStats stats;
    encoder.encode_view(1, view, s.color.view(), s.depth.view(), background_color, &stats);
    view.depth_convention = DepthConvention::reversed;
    encoder.encode_view(2, view, s.color.view(), s.depth.view(), background_color, &stats);
    EXPECT_EQ(stats.unchanged_tiles, 0u);
    auto bigger = test::simple_view(5, 192, 128);
    const auto s2 = scene(192, 128, DepthConvention::standard);
    encoder.encode_view(3, bigger, s2.color.view(), s2.depth.view(), background_color, &stats);
    EXPECT_EQ(stats.unchanged_tiles, 0u);
}

TEST(FrameDecoder, ReportsTheFirstBadTileAndDecodesTheRest) {
    ThreadPool pool(2);
    FrameEncoder encoder(pool);
    encoder.set_settings(jpeg_quant(0));
    auto view = test::simple_view(5, 128, 128);
    const auto s = scene(128, 128, DepthConvention::standard);
    auto tiles = encoder.encode_view(1, view, s.color.view(), s.depth.view(), background_color);
    tiles[3].data.resize(tiles[3].data.size() / 2);
    Decoded d(128, 128, DepthConvention::standard);
    const auto error = decode(pool, tiles, d);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::decode_failed);
    EXPECT_NE(d.depth.at(0, 0), -1.0f) << "the other tiles were still decoded";
    tiles[0].view_id = 6;  // now tile 0 is bad too, and comes first
    for (int run = 0; run < 20; ++run) EXPECT_EQ(decode(pool, tiles, d)->code, ErrorCode::value_out_of_range);
}

TEST(FrameDecoder, OverlappingTilesAreRefusedBeforeAnyIsDecoded) {
    ThreadPool pool(2);
    FrameEncoder encoder(pool);
    encoder.set_settings(jpeg_quant(0));
    const auto view = test::simple_view(5, 128, 128);
    const auto s = scene(128, 128, DepthConvention::standard);
    auto tiles = encoder.encode_view(1, view, s.color.view(), s.depth.view(), background_color);
    ASSERT_FALSE(first_overlapping_tile(tiles)) << "a grid of tiles, colour and depth at the same (x, y), does not overlap";
    // A depth tile moved by half a tile: it covers pixels of its neighbours without sharing their (x, y).
    std::size_t moved = 0;
    while (tiles[moved].layer != Layer::depth || tiles[moved].x != 0) ++moved;
    tiles[moved].x = 32;
    tiles[moved].y = 32;
    const auto first = first_overlapping_tile(tiles);
    ASSERT_TRUE(first);
    Decoded d(128, 128, DepthConvention::standard);
    const auto error = decode(pool, tiles, d);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::value_out_of_range);
    EXPECT_NE(error->text.find("overlaps"), std::string::npos) << error->text;
    EXPECT_EQ(d.depth.at(64, 64), -1.0f) << "nothing was decoded";
}

TEST(FrameDecoder, ADepthTileIsCheckedAgainstTheDepthView) {
    ThreadPool pool(1);
    Image<Rgba8> color(64, 64);
    Image<float> depth(32, 32, -1.0f);  // a depth buffer smaller than the colour one
    ViewTarget target{color.view(), depth.view(), DepthConvention::standard, background_color};
    Tile t;
    t.frame_id = 1;
    t.view_id = 5;
    t.layer = Layer::depth;
    t.codec = Codec::f32;
    t.x = 32;
    t.w = 32;
    t.h = 32;
    t.tile_flags = tile_flag::background;
    const std::vector<Tile> tiles{t};
    const auto error = decode_tiles(pool, tiles, [&](std::uint16_t) { return &target; });
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::value_out_of_range);
}
