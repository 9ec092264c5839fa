// Every codec and entropy chain through the tile interface: round trips with
// their error bounds, JPEG at the extremes of tile size, zfp's three modes,
// and corrupt or mislabelled data refused with ERROR 9 instead of a crash.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <functional>
#include <random>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant.hpp"
#include "protocol/codec/entropy.hpp"
#include "protocol/codec/jpeg_codec.hpp"
#include "protocol/codec/raw_codecs.hpp"
#include "protocol/codec/tile_codec.hpp"
#include "protocol/codec/zfp_codec.hpp"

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

TEST(TileCodecs, CodecOfTheWrongLayerIs6AsInValidation) {
    // Message validation calls this 6 (a field outside its allowed set); the decoders agree.
    Image<float> depth(4, 4);
    Image<Rgba8> color(4, 4);
    for (std::uint8_t id = 0; id < 10; ++id) {
        Tile t;
        t.codec = static_cast<Codec>(id);
        t.w = t.h = 4;
        t.raw_size = 64;
        t.data.assign(64, 0);
        if (!codec_fits_layer(t.codec, Layer::depth)) {
            t.layer = Layer::depth;
            EXPECT_EQ(decode_depth(t, DepthConvention::standard, depth.view())->code, ErrorCode::value_out_of_range) << int(id);
        }
        if (!codec_fits_layer(t.codec, Layer::color)) {
            t.layer = Layer::color;
            EXPECT_EQ(decode_color(t, color.view())->code, ErrorCode::value_out_of_range) << int(id);
        }
    }
}

TEST(TileCodecs, HeaderSizesThatDoNotFitAreDecodeFailed) {
    Image<float> out(8, 8);
    Tile t;
    t.layer = Layer::depth;
    t.codec = Codec::f32;
    t.w = t.h = 8;
    t.raw_size = 8 * 8 * 4;
    t.data.assign(8 * 8 * 4 + 4, 0);  // data_size ≠ raw_size without an entropy stage
    EXPECT_EQ(decode_depth(t, DepthConvention::standard, out.view())->code, ErrorCode::decode_failed);
    // A JPEG or zfp raw_size past its bound is refused before anything of that size is reserved.
    t.codec = Codec::zfp;
    t.entropy = Entropy::lz4;
    t.raw_size = 0xFFFFFFFF;
    t.data.assign(16, 0);
    EXPECT_EQ(decode_depth(t, DepthConvention::standard, out.view())->code, ErrorCode::decode_failed);
}

// ---- every decoder checks its own input, called directly --------------------------

namespace {

// A 13×7 tile inside a frame of guard pixels: a decoder that refuses its input
// must leave the whole frame as it was, one that accepts it must stay inside the tile.
constexpr int tile_w = 13, tile_h = 7;
template <class Pixel>
struct GuardedTile {
    static Pixel guard() {
        if constexpr (std::is_same_v<Pixel, float>) return -5.0f;
        else return Rgba8{1, 2, 3, 4};
    }
    Image<Pixel> frame{tile_w + 7, tile_h + 5, guard()};
    ImageView<Pixel> tile() { return frame.view().sub(3, 2, tile_w, tile_h); }
    bool inside(int x, int y) const { return x >= 3 && x < 3 + tile_w && y >= 2 && y < 2 + tile_h; }
    bool untouched(bool inside_too) const {
        for (int y = 0; y < frame.height(); ++y)
            for (int x = 0; x < frame.width(); ++x)
                if ((inside_too || !inside(x, y)) && !(frame.at(x, y) == guard())) return false;
        return true;
    }
};

template <class Pixel>
using RawDecoder = std::function<bool(std::span<const std::uint8_t>, ImageView<Pixel>)>;

// Short, long, empty, and sized for another tile: refused, nothing written.
// Every byte 0xFF at the right size: accepted, written inside the tile only.
template <class Pixel>
void expect_exact_input_size(const char* name, const RawDecoder<Pixel>& decode, std::size_t bytes, std::size_t other_tile_bytes,
                             const std::function<bool(Pixel)>& all_ones_decodes_to) {
    ASSERT_NE(bytes, other_tile_bytes);
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, bytes - 1, bytes + 1, 2 * bytes, other_tile_bytes}) {
        GuardedTile<Pixel> g;
        const std::vector<std::uint8_t> in(n, 0x5a);
        EXPECT_FALSE(decode(in, g.tile())) << name << " accepted " << n << " bytes for " << bytes;
        EXPECT_TRUE(g.untouched(true)) << name << " wrote while refusing " << n << " bytes";
    }
    GuardedTile<Pixel> g;
    const std::vector<std::uint8_t> ones(bytes, 0xFF);
    ASSERT_TRUE(decode(ones, g.tile())) << name;
    EXPECT_TRUE(g.untouched(false)) << name << " wrote outside its tile";
    for (int y = 0; y < tile_h; ++y)
        for (int x = 0; x < tile_w; ++x) ASSERT_TRUE(all_ones_decodes_to(g.tile().at(x, y))) << name << " (" << x << ", " << y << ")";
}

std::size_t pixels_of(int w, int h) { return std::size_t(w) * std::size_t(h); }

}  // namespace

TEST(DecoderInput, RawCodecsNeedExactlyTheirBytes) {
    expect_exact_input_size<Rgba8>("RGBA8", rgba8_decode, pixels_of(tile_w, tile_h) * 4, pixels_of(tile_w + 1, tile_h) * 4,
                                   [](Rgba8 p) { return p == Rgba8{255, 255, 255, 255}; });
    expect_exact_input_size<float>("F32", f32_decode, pixels_of(tile_w, tile_h) * 4, pixels_of(tile_w, tile_h + 1) * 4,
                                   [](float d) { return std::bit_cast<std::uint32_t>(d) == 0xFFFFFFFFu; });  // a NaN, bit for bit
    expect_exact_input_size<float>("U24", u24_decode, pixels_of(tile_w, tile_h) * 3, pixels_of(tile_w + 1, tile_h) * 3,
                                   [](float d) { return d == 1.0f; });  // level 2^24 − 1
}

TEST(DecoderInput, QuantDecodersNeedExactlyTheirBlocks) {
    // 13×7 is 4×2 blocks; 17×7 is 5×2. All ones: a = b = the top level, so every pixel decodes to 1.
    const std::size_t bytes = 4 * 2 * 12, other = 5 * 2 * 12;
    ASSERT_EQ(quant_encoded_size(tile_w, tile_h), bytes);
    for (auto kind : {QuantKind::q24, QuantKind::q16})
        for (auto c : {DepthConvention::standard, DepthConvention::reversed}) {
            const char* name = kind == QuantKind::q24 ? "QUANT24" : "QUANT16";
            auto one = [](float d) { return d == 1.0f; };
            expect_exact_input_size<float>(name, [&](auto in, auto out) { return quant_decode(kind, in, c, out); }, bytes, other, one);
            expect_exact_input_size<float>(name, [&](auto in, auto out) { return reference::quant_decode(kind, in, c, out); }, bytes,
                                           other, one);
        }
}

TEST(DecoderInput, JpegMustBeExactlyOneJpegOfTheTilesSize) {
    const auto img = gradient(tile_w + 1, tile_h);
    ScratchBuffer buffer;
    const std::size_t n = jpeg_encode(img.view().sub(0, 0, tile_w, tile_h), 90, JpegSubsampling::s444, buffer);
    const std::vector<std::uint8_t> jpeg(buffer.data(), buffer.data() + n);
    const std::size_t m = jpeg_encode(img.view(), 90, JpegSubsampling::s420, buffer);
    const std::vector<std::uint8_t> other_size(buffer.data(), buffer.data() + m);
    {
        GuardedTile<Rgba8> g;
        ASSERT_TRUE(jpeg_decode(jpeg, g.tile()));
        EXPECT_TRUE(g.untouched(false));
    }
    auto longer = jpeg;
    longer.push_back(0);
    const std::vector<std::uint8_t> ones(jpeg.size(), 0xFF);
    const std::pair<const char*, std::vector<std::uint8_t>> refused[] = {
        {"empty", {}},
        {"short", std::vector<std::uint8_t>(jpeg.begin(), jpeg.end() - 1)},
        {"cut in half", std::vector<std::uint8_t>(jpeg.begin(), jpeg.begin() + std::ptrdiff_t(jpeg.size() / 2))},
        {"followed by a byte", longer},
        {"a JPEG of another size", other_size},
        {"all 0xFF", ones},
    };
    for (const auto& [what, bytes] : refused) {
        GuardedTile<Rgba8> g;
        EXPECT_FALSE(jpeg_decode(bytes, g.tile())) << what;
        EXPECT_TRUE(g.untouched(false)) << what << ": wrote outside its tile";
    }
}

TEST(DecoderInput, ZfpMustBeExactlyOneStreamOfTheTilesSize) {
    const auto depth = sphere(64, 64, DepthConvention::standard);
    auto stream_of = [&](int w, int h, double parameter) {
        ScratchBuffer buffer;
        const std::size_t n = zfp_encode(depth.view().sub(0, 0, w, h), parameter, buffer);
        return std::vector<std::uint8_t>(buffer.data(), buffer.data() + n);
    };
    for (double parameter : {0.0, 16.0, 1.0 / 1024, -8.0}) {
        const auto stream = stream_of(tile_w, tile_h, parameter);
        {
            GuardedTile<float> g;
            ASSERT_TRUE(zfp_decode(stream, g.tile())) << parameter;
            EXPECT_TRUE(g.untouched(false));
        }
        auto longer = stream;
        longer.insert(longer.end(), 8, 0);
        // The header of a 64×64 array in front of the 13×7 tile's bytes: the header claims more blocks than
        // the bytes hold, so decoding would run into our padding: refused (and never read past the buffer).
        auto claims_bigger = stream_of(64, 64, parameter);
        claims_bigger.resize(stream.size());
        const std::pair<const char*, std::vector<std::uint8_t>> refused[] = {
            {"empty", {}},
            {"one word short", std::vector<std::uint8_t>(stream.begin(), stream.end() - 8)},
            {"followed by a word", longer},
            {"a stream of another size", stream_of(tile_w + 1, tile_h, parameter)},
            {"all 0xFF", std::vector<std::uint8_t>(stream.size(), 0xFF)},
        };
        for (const auto& [what, bytes] : refused) {
            GuardedTile<float> g;
            EXPECT_FALSE(zfp_decode(bytes, g.tile())) << what << ", zfp " << parameter;
            EXPECT_TRUE(g.untouched(false)) << what << ": wrote outside its tile";
        }
        Image<float> big(64, 64);
        EXPECT_FALSE(zfp_decode(claims_bigger, big.view())) << "a header claiming more than the bytes hold, zfp " << parameter;
        EXPECT_TRUE(zfp_decode(stream_of(64, 64, parameter), big.view())) << "the whole 64×64 stream decodes";
    }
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
