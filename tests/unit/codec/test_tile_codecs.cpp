// Every codec and entropy chain through the tile interface: round trips with
// their error bounds, JPEG at the extremes of tile size, zfp's three modes,
// and corrupt or mislabelled data refused with ERROR 9 instead of a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/entropy.hpp"
#include "protocol/codec/tile_codec.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;

namespace {

Image<Rgba8> gradient(int w, int h) {
    Image<Rgba8> img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y) = Rgba8{std::uint8_t(x * 255 / std::max(1, w - 1)), std::uint8_t(y * 255 / std::max(1, h - 1)),
                                 std::uint8_t((x + y) % 256), std::uint8_t(x % 7 * 30)};
    return img;
}

Image<float> sphere(int w, int h, DepthConvention c) {
    Image<float> img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = (x + 0.5) / w * 2 - 1, dy = (y + 0.5) / h * 2 - 1, r2 = dx * dx + dy * dy;
            const float d = r2 >= 0.8 ? far_depth(c) : static_cast<float>(0.5 - 0.2 * std::sqrt(0.8 - r2));
            img.at(x, y) = c == DepthConvention::reversed && r2 < 0.8 ? 1.0f - d : d;
        }
    return img;
}

Tile as_tile(const EncodedTile& e, Layer layer, Codec codec, int w, int h, JpegSubsampling s = JpegSubsampling::s444) {
    Tile t;
    t.layer = layer;
    t.codec = codec;
    t.entropy = e.entropy;
    t.jpeg_subsampling = s;
    t.w = static_cast<std::uint16_t>(w);
    t.h = static_cast<std::uint16_t>(h);
    t.raw_size = e.raw_size;
    t.data = e.data;
    return t;
}

double psnr(const Image<Rgba8>& a, const Image<Rgba8>& b) {
    double se = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (auto [p, q] : {std::pair{a.data()[i].r, b.data()[i].r}, {a.data()[i].g, b.data()[i].g}, {a.data()[i].b, b.data()[i].b}})
            se += (double(p) - q) * (double(p) - q);
    const double mse = se / (3.0 * a.size());
    return mse == 0 ? 999 : 10 * std::log10(255.0 * 255.0 / mse);
}

constexpr Entropy entropies[] = {Entropy::none, Entropy::lz4, Entropy::zstd};

}  // namespace

TEST(ColorCodecs, Rgba8IsLosslessWithEveryEntropyStage) {
    const auto img = gradient(100, 37);
    for (Entropy e : entropies) {
        LayerEncoding enc;
        enc.codec = Codec::rgba8;
        enc.entropy = e;
        const auto encoded = encode_color(img.view(), enc);
        EXPECT_EQ(encoded.raw_size, 100u * 37 * 4);
        Image<Rgba8> out(100, 37);
        ASSERT_FALSE(decode_color(as_tile(encoded, Layer::color, Codec::rgba8, 100, 37), out.view()));
        for (std::size_t i = 0; i < img.size(); ++i) ASSERT_EQ(out.data()[i], img.data()[i]);
    }
}

TEST(ColorCodecs, JpegQualityAndSubsampling) {
    const auto img = gradient(256, 256);
    for (auto s : {JpegSubsampling::s444, JpegSubsampling::s422, JpegSubsampling::s420})
        for (int q : {1, 50, 90, 100}) {
            LayerEncoding enc;
            enc.codec = Codec::jpeg;
            enc.jpeg_quality = q;
            enc.jpeg_subsampling = s;
            const auto encoded = encode_color(img.view(), enc);
            Image<Rgba8> out(256, 256);
            ASSERT_FALSE(decode_color(as_tile(encoded, Layer::color, Codec::jpeg, 256, 256, s), out.view()));
            for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out.data()[i].a, 255) << "alpha decodes as 255";
            if (q >= 90) {
                EXPECT_GT(psnr(img, out), 30.0) << q;
            }
            if (q == 100 && s == JpegSubsampling::s444) {
                EXPECT_GT(psnr(img, out), 45.0);
            }
        }
}

TEST(ColorCodecs, JpegOfOnePixelAndOf8191Wide) {
    for (auto [w, h] : {std::pair{1, 1}, {8191, 2}, {3, 5}}) {
        const auto img = gradient(w, h);
        LayerEncoding enc;
        enc.codec = Codec::jpeg;
        enc.jpeg_quality = 95;
        const auto encoded = encode_color(img.view(), enc);
        Image<Rgba8> out(w, h);
        ASSERT_FALSE(decode_color(as_tile(encoded, Layer::color, Codec::jpeg, w, h), out.view())) << w << "x" << h;
        EXPECT_GT(psnr(img, out), 25.0) << w << "x" << h;
    }
}

TEST(ColorCodecs, JpegFromAStridedSubView) {
    const auto frame = gradient(300, 200);
    const auto tile = frame.view().sub(37, 50, 64, 64);
    LayerEncoding enc;
    enc.codec = Codec::jpeg;
    enc.jpeg_quality = 100;
    const auto encoded = encode_color(tile, enc);
    Image<Rgba8> out(300, 200);
    ASSERT_FALSE(decode_color(as_tile(encoded, Layer::color, Codec::jpeg, 64, 64), out.view().sub(37, 50, 64, 64)));
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) ASSERT_NEAR(out.at(37 + x, 50 + y).r, frame.at(37 + x, 50 + y).r, 6);
}

TEST(ColorCodecs, CorruptJpegIsDecodeFailed) {
    const auto img = gradient(64, 64);
    LayerEncoding enc;
    enc.codec = Codec::jpeg;
    auto encoded = encode_color(img.view(), enc);
    Image<Rgba8> out(64, 64);
    auto truncated = as_tile(encoded, Layer::color, Codec::jpeg, 64, 64);
    truncated.data.resize(truncated.data.size() / 2);
    truncated.raw_size = static_cast<std::uint32_t>(truncated.data.size());
    EXPECT_EQ(decode_color(truncated, out.view())->code, ErrorCode::decode_failed);
    auto garbage = truncated;
    for (auto& b : garbage.data) b = 0x5a;
    EXPECT_EQ(decode_color(garbage, out.view())->code, ErrorCode::decode_failed);
    // A valid JPEG of another size is not this tile.
    Image<Rgba8> other(32, 64);
    EXPECT_EQ(decode_color(as_tile(encoded, Layer::color, Codec::jpeg, 32, 64), other.view())->code, ErrorCode::decode_failed);
}

TEST(DepthCodecs, EveryCodecAndEntropyChainRoundTrips) {
    struct Case {
        Codec codec;
        double zfp;
        double tolerance;  // max |error| of surface pixels
        bool background_exact;
    };
    const Case cases[] = {
        {Codec::f32, 0, 0, true},
        {Codec::u24, 0, 1.0 / u24_max, true},
        {Codec::quant24, 0, 6e-3, true},  // silhouette blocks span up to 0.06 in depth: S/12
        {Codec::quant16, 0, 2.5e-3, true},
        {Codec::zfp, 0.0, 0, true},        // reversible
        {Codec::zfp, 1.0 / 1024, 1.0 / 1024, false},  // accuracy
        {Codec::zfp, 16, 0.05, false},     // precision
        {Codec::zfp, -8, 0.2, false},      // fixed rate
    };
    for (auto conv : {DepthConvention::standard, DepthConvention::reversed}) {
        const auto img = sphere(96, 80, conv);
        for (const Case& c : cases)
            for (Entropy e : entropies) {
                LayerEncoding enc;
                enc.codec = c.codec;
                enc.entropy = e;
                enc.zfp_parameter = c.zfp;
                const auto encoded = encode_depth(img.view(), conv, enc);
                Image<float> out(96, 80, -1.0f);
                const auto error = decode_depth(as_tile(encoded, Layer::depth, c.codec, 96, 80), conv, out.view());
                ASSERT_FALSE(error) << error->text;
                double worst = 0;
                for (std::size_t i = 0; i < img.size(); ++i) {
                    const bool bg = is_background(img.data()[i], conv);
                    if (c.background_exact) {
                        ASSERT_EQ(bg, out.data()[i] == far_depth(conv)) << to_string(c.codec);
                    }
                    if (!bg) worst = std::max(worst, std::abs(double(out.data()[i]) - img.data()[i]));
                }
                EXPECT_LE(worst, c.tolerance) << to_string(c.codec) << " zfp " << c.zfp;
            }
    }
}

TEST(DepthCodecs, EntropyIsDroppedWhereItSavesNothing) {
    std::mt19937 rng(1);
    Image<float> noise(64, 64);
    for (std::size_t i = 0; i < noise.size(); ++i) noise.data()[i] = std::uniform_real_distribution<float>(0, 1)(rng);
    LayerEncoding enc;
    enc.codec = Codec::f32;
    enc.entropy = Entropy::lz4;
    const auto encoded = encode_depth(noise.view(), DepthConvention::standard, enc);
    EXPECT_EQ(encoded.entropy, Entropy::none);
    EXPECT_EQ(encoded.data.size(), encoded.raw_size);
}

TEST(DepthCodecs, CorruptDataIsDecodeFailed) {
    const auto img = sphere(64, 64, DepthConvention::standard);
    Image<float> out(64, 64);
    for (Codec codec : {Codec::zfp, Codec::quant24, Codec::f32})
        for (Entropy e : {Entropy::lz4, Entropy::zstd}) {
            LayerEncoding enc;
            enc.codec = codec;
            enc.entropy = e;
            auto tile = as_tile(encode_depth(img.view(), DepthConvention::standard, enc), Layer::depth, codec, 64, 64);
            ASSERT_EQ(tile.entropy, e) << "a sphere compresses";
            auto cut = tile;
            cut.data.resize(cut.data.size() / 2);
            EXPECT_EQ(decode_depth(cut, DepthConvention::standard, out.view())->code, ErrorCode::decode_failed) << to_string(codec);
            auto wrong_size = tile;
            wrong_size.raw_size += 12;
            EXPECT_EQ(decode_depth(wrong_size, DepthConvention::standard, out.view())->code, ErrorCode::decode_failed);
        }
    // A zfp stream of another size, and one whose header is garbage.
    LayerEncoding zfp;
    zfp.codec = Codec::zfp;
    auto small = encode_depth(img.view().sub(0, 0, 32, 32), DepthConvention::standard, zfp);
    EXPECT_EQ(decode_depth(as_tile(small, Layer::depth, Codec::zfp, 64, 64), DepthConvention::standard, out.view())->code,
              ErrorCode::decode_failed);
    auto forged = as_tile(small, Layer::depth, Codec::zfp, 32, 32);
    for (std::size_t i = 0; i < 8 && i < forged.data.size(); ++i) forged.data[i] ^= 0xff;
    Image<float> out32(32, 32);
    EXPECT_EQ(decode_depth(forged, DepthConvention::standard, out32.view())->code, ErrorCode::decode_failed);
}

TEST(DepthCodecs, WrongLayerCodecIs8) {
    Tile t;
    t.layer = Layer::depth;
    t.codec = Codec::rgba8;
    t.w = t.h = 4;
    Image<float> out(4, 4);
    EXPECT_EQ(decode_depth(t, DepthConvention::standard, out.view())->code, ErrorCode::codec_unsupported);
}

TEST(Entropy, RoundTripAndRefusals) {
    std::vector<std::uint8_t> data(10000);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i / 100);
    for (Entropy e : {Entropy::lz4, Entropy::zstd})
        for (int level : {-5, 1, 9}) {
            ScratchBuffer scratch;
            const std::size_t n = entropy_encode(e, data, EntropyLevel{std::max(1, -level), level}, scratch);
            EXPECT_LT(n, data.size() / 10);
            const std::vector<std::uint8_t> packed(scratch.data(), scratch.data() + n);
            std::vector<std::uint8_t> back(data.size());
            ASSERT_TRUE(entropy_decode(e, packed, back));
            EXPECT_EQ(back, data);
            std::vector<std::uint8_t> too_small(data.size() - 1);
            EXPECT_FALSE(entropy_decode(e, packed, too_small));
            std::vector<std::uint8_t> too_large(data.size() + 1);
            EXPECT_FALSE(entropy_decode(e, packed, too_large));
        }
    std::vector<std::uint8_t> garbage(100, 0xee), out(1000);
    EXPECT_FALSE(entropy_decode(Entropy::lz4, garbage, out));
    EXPECT_FALSE(entropy_decode(Entropy::zstd, garbage, out));
}
