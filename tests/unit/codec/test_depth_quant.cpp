// QUANT24, QUANT16 and U24 on the stiff cases: exact background in both
// conventions, extreme and non-finite depths, degenerate blocks, edge blocks,
// the whole u24 range, the stated error bound, and the vector kernels (U24,
// QUANT24, QUANT16) against the reference implementation, byte for byte and
// bit for bit, on random, smooth, hand-made and rounding-edge input.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant.hpp"
#include "protocol/codec/raw_codecs.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;

namespace {

constexpr DepthConvention conventions[] = {DepthConvention::standard, DepthConvention::reversed};
constexpr QuantKind kinds[] = {QuantKind::q24, QuantKind::q16};
std::uint32_t max_of(QuantKind k) { return k == QuantKind::q24 ? u24_max : u16_max; }
const char* name_of(QuantKind k) { return k == QuantKind::q24 ? "QUANT24" : "QUANT16"; }

Image<float> round_trip(QuantKind kind, const Image<float>& in, DepthConvention c) {
    std::vector<std::uint8_t> bytes(quant_encoded_size(in.width(), in.height()));
    quant_encode(kind, in.view(), c, bytes);
    Image<float> out(in.width(), in.height(), -7.0f);
    EXPECT_TRUE(quant_decode(kind, bytes, c, out.view()));
    return out;
}

// A tile of surfaces at random depths with a random share of background.
Image<float> random_depth(int w, int h, DepthConvention c, double background_share, std::mt19937& rng) {
    Image<float> img(w, h);
    std::uniform_real_distribution<float> depth(0.0f, 1.0f);
    std::bernoulli_distribution bg(background_share);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.at(x, y) = bg(rng) ? far_depth(c) : depth(rng);
    return img;
}

// Smooth surfaces (a tilted plane with a step), like rendered geometry, with background around.
Image<float> surface_depth(int w, int h, DepthConvention c) {
    Image<float> img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double r = std::hypot(x - w / 2.0, y - h / 2.0);
            float d = static_cast<float>(0.3 + 0.0004 * x + 0.0002 * y + (x > w / 2 ? 0.1 : 0.0));
            if (c == DepthConvention::reversed) d = 1.0f - d;
            img.at(x, y) = r > 0.45 * std::min(w, h) ? far_depth(c) : d;
        }
    return img;
}

// Blocks whose surface levels span 0..20 (QUANT16's small-span table and beyond it), some with background.
Image<float> small_span_depth(int w, int h, QuantKind kind, DepthConvention c, std::mt19937& rng) {
    const std::uint32_t m = max_of(kind);
    Image<float> img(w, h);
    std::uniform_int_distribution<std::uint32_t> base(2, m - 40), span(0, 20);
    std::bernoulli_distribution bg(0.15);
    for (int by = 0; by < h; by += 4)
        for (int bx = 0; bx < w; bx += 4) {
            const std::uint32_t lo = base(rng), s = span(rng);
            std::uniform_int_distribution<std::uint32_t> level(lo, lo + s);
            for (int y = by; y < std::min(by + 4, h); ++y)
                for (int x = bx; x < std::min(bx + 4, w); ++x) img.at(x, y) = bg(rng) ? far_depth(c) : level_to_depth(level(rng), m);
        }
    return img;
}

void expect_background_exact(const Image<float>& in, const Image<float>& out, DepthConvention c, const char* what) {
    for (int y = 0; y < in.height(); ++y)
        for (int x = 0; x < in.width(); ++x) {
            const bool was_bg = is_background(in.at(x, y), c);
            const bool is_bg = out.at(x, y) == far_depth(c);
            ASSERT_EQ(was_bg, is_bg) << what << " pixel (" << x << ", " << y << ") depth " << in.at(x, y) << " → " << out.at(x, y);
        }
}

}  // namespace

TEST(DepthLevels, MappingRules) {
    for (auto c : conventions) {
        const std::uint32_t far = far_level(c, u24_max);
        EXPECT_EQ(depth_to_level(far_depth(c), c, u24_max), far);
        EXPECT_EQ(depth_to_level(std::nanf(""), c, u24_max), far) << "NaN is background";
        // Infinities and out-of-range values are surfaces, clamped, never background.
        for (float d : {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), 2.0f, -1.0f,
                        std::nextafter(1.0f, 0.0f), 0.0f, 1.0f, std::numeric_limits<float>::denorm_min(),
                        std::numeric_limits<float>::min()}) {
            if (d == far_depth(c)) continue;
            EXPECT_NE(depth_to_level(d, c, u24_max), far) << d;
        }
    }
    EXPECT_EQ(depth_to_level(0.0f, DepthConvention::standard, u24_max), 0u);
    EXPECT_EQ(depth_to_level(std::nextafter(1.0f, 0.0f), DepthConvention::standard, u24_max), u24_max - 1);
    EXPECT_EQ(depth_to_level(1.0f, DepthConvention::reversed, u24_max), u24_max);
    EXPECT_EQ(depth_to_level(std::numeric_limits<float>::denorm_min(), DepthConvention::reversed, u24_max), 1u);
    EXPECT_EQ(level_to_depth(u24_max, u24_max), 1.0f);
    EXPECT_EQ(level_to_depth(0, u24_max), 0.0f);
    EXPECT_LT(level_to_depth(u24_max - 1, u24_max), 1.0f);
}

TEST(DepthQuant, BackgroundExactAndSurfaceNeverBackground) {
    std::mt19937 rng(7);
    for (auto kind : kinds)
        for (auto c : conventions)
            for (double share : {0.0, 0.1, 0.5, 0.9, 1.0}) {
                const auto in = random_depth(67, 45, c, share, rng);
                expect_background_exact(in, round_trip(kind, in, c), c, name_of(kind));
            }
}

TEST(DepthQuant, ExtremeDepthsStayOnTheirSide) {
    const float specials[] = {0.0f,
                              1.0f,
                              std::nextafter(1.0f, 0.0f),
                              std::numeric_limits<float>::min(),
                              std::numeric_limits<float>::denorm_min(),
                              1e-40f,
                              std::nanf(""),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(),
                              -0.0f};
    for (auto kind : kinds)
        for (auto c : conventions) {
            // Every pair of special values in one block, with background beside them.
            for (float p : specials)
                for (float q : specials) {
                    Image<float> in(4, 4, far_depth(c));
                    in.at(0, 0) = p;
                    in.at(3, 3) = q;
                    in.at(1, 2) = p;
                    const auto out = round_trip(kind, in, c);
                    expect_background_exact(in, out, c, name_of(kind));
                    for (float v : {out.at(0, 0), out.at(3, 3)}) EXPECT_TRUE(v >= 0.0f && v <= 1.0f);
                }
        }
}

TEST(DepthQuant, ConstantBlocksDecodeExactly) {
    for (auto kind : kinds)
        for (auto c : conventions)
            for (std::uint32_t level : {0u, 1u, 2u, 1000u, max_of(kind) / 2, max_of(kind) - 1}) {
                const float d = level_to_depth(level, max_of(kind));
                if (d == far_depth(c)) continue;
                Image<float> in(8, 8, d);
                const auto out = round_trip(kind, in, c);
                for (int i = 0; i < 64; ++i) ASSERT_EQ(out.data()[i], d) << name_of(kind) << " level " << level;
            }
}

TEST(DepthQuant, BackgroundPlusOneValueDecodesExactly) {
    // The case that breaks the older implementation this protocol replaces.
    for (auto kind : kinds)
        for (auto c : conventions)
            for (std::uint32_t level : {0u, 1u, 2u, 77777u % max_of(kind), max_of(kind) - 2, max_of(kind) - 1}) {
                const float d = level_to_depth(level, max_of(kind));
                if (d == far_depth(c)) continue;
                for (int surface_pixels : {1, 8, 15}) {
                    Image<float> in(4, 4, far_depth(c));
                    for (int i = 0; i < surface_pixels; ++i) in.data()[i * 16 / surface_pixels] = d;
                    const auto out = round_trip(kind, in, c);
                    for (int i = 0; i < 16; ++i) ASSERT_EQ(out.data()[i], in.data()[i]) << name_of(kind) << " level " << level;
                }
            }
}

TEST(DepthQuant, TwoSurfacesPlusBackground) {
    for (auto kind : kinds)
        for (auto c : conventions) {
            const std::uint32_t m = max_of(kind);
            Image<float> in(4, 4, far_depth(c));
            const float nearer = level_to_depth(m / 4, m), farther = level_to_depth(m / 2, m);
            for (int i = 0; i < 6; ++i) in.data()[i] = nearer;
            for (int i = 6; i < 12; ++i) in.data()[i] = farther;
            const auto out = round_trip(kind, in, c);
            // Both end points are stored exactly: two planes and background resolve in one block.
            for (int i = 0; i < 16; ++i) EXPECT_EQ(out.data()[i], in.data()[i]) << name_of(kind) << " pixel " << i;
        }
}

TEST(DepthQuant, PartialBlocksAtTileEdges) {
    std::mt19937 rng(11);
    for (auto [w, h] : {std::pair{1, 1}, {3, 5}, {1023, 1}, {17, 1024}, {2, 7}})
        for (auto kind : kinds)
            for (auto c : conventions) {
                const auto in = random_depth(w, h, c, 0.3, rng);
                const auto out = round_trip(kind, in, c);
                expect_background_exact(in, out, c, name_of(kind));
                // Decoding writes the tile's pixels only, never past its edge.
                Image<float> wide(w + 3, h + 3, -5.0f);
                std::vector<std::uint8_t> bytes(quant_encoded_size(w, h));
                quant_encode(kind, in.view(), c, bytes);
                ASSERT_TRUE(quant_decode(kind, bytes, c, wide.view().sub(0, 0, w, h)));
                for (int y = 0; y < h + 3; ++y)
                    for (int x = 0; x < w + 3; ++x)
                        if (x >= w || y >= h) {
                            ASSERT_EQ(wide.at(x, y), -5.0f) << w << "x" << h;
                        }
            }
}

TEST(DepthQuant, StaircaseOverTheWholeU24Range) {
    // 4096 × 4096 levels → 2^24 distinct depths, each block a step of 16 levels.
    const int w = 4096, h = 4096;
    Image<float> in(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) in.at(x, y) = level_to_depth(std::min<std::uint32_t>(std::uint32_t(y) * w + x, u24_max - 1), u24_max);
    const auto out = round_trip(QuantKind::q24, in, DepthConvention::standard);
    std::uint32_t worst = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const auto a = depth_to_level(in.at(x, y), DepthConvention::standard, u24_max);
            const auto b = depth_to_level(out.at(x, y), DepthConvention::standard, u24_max);
            worst = std::max(worst, a > b ? a - b : b - a);
        }
    // A block spans 3·4096 + 3 levels in its 4 rows: S/14 + 1 ≈ 878.
    EXPECT_LE(worst, (3u * 4096 + 3) / 14 + 1);
    expect_background_exact(in, out, DepthConvention::standard, "staircase");
}

TEST(DepthQuant, StatedErrorBoundPerBlock) {
    std::mt19937 rng(3);
    for (auto kind : kinds)
        for (auto c : conventions)
            for (double share : {0.0, 0.4}) {
                const std::uint32_t m = max_of(kind);
                const std::uint32_t div = kind == QuantKind::q24 ? (share > 0 ? 12 : 14) : (share > 0 ? 28 : 30);
                for (int trial = 0; trial < 200; ++trial) {
                    // Spans from a few levels to the full range.
                    std::uniform_real_distribution<double> centre(0.1, 0.9);
                    const double span = std::pow(10.0, -1.0 - 6.0 * trial / 200.0);
                    const double mid = centre(rng);
                    Image<float> in(4, 4);
                    std::uniform_real_distribution<double> jitter(-span / 2, span / 2);
                    std::bernoulli_distribution bg(share);
                    bool any_bg = false;
                    for (int i = 0; i < 16; ++i) {
                        const bool b = i > 0 && bg(rng);
                        any_bg |= b;
                        in.data()[i] = b ? far_depth(c) : static_cast<float>(mid + jitter(rng));
                    }
                    const auto out = round_trip(kind, in, c);
                    std::uint32_t lo = UINT32_MAX, hi = 0;
                    for (int i = 0; i < 16; ++i)
                        if (!is_background(in.data()[i], c)) {
                            lo = std::min(lo, depth_to_level(in.data()[i], c, m));
                            hi = std::max(hi, depth_to_level(in.data()[i], c, m));
                        }
                    // Stated in depth: S/div + 1 levels of quantisation, plus one level for the
                    // mapping to levels and the float division back.
                    const double bound = (double((hi - lo) / div) + 2.0) / m;
                    for (int i = 0; i < 16; ++i) {
                        if (is_background(in.data()[i], c)) continue;
                        ASSERT_LE(std::abs(double(out.data()[i]) - double(in.data()[i])), bound)
                            << name_of(kind) << " span " << hi - lo << (any_bg ? " with background" : "");
                    }
                }
            }
}

TEST(DepthQuant, EncoderPicksTheNearestWeight) {
    // Decoded levels of every block must be the nearest the block's end points allow.
    std::mt19937 rng(5);
    for (auto c : conventions) {
        const auto in = random_depth(64, 64, c, 0.2, rng);
        std::vector<std::uint8_t> bytes(quant_encoded_size(64, 64));
        quant_encode(QuantKind::q24, in.view(), c, bytes);
        Image<float> out(64, 64);
        ASSERT_TRUE(quant_decode(QuantKind::q24, bytes, c, out.view()));
        for (std::size_t block = 0; block < bytes.size() / 12; ++block) {
            const std::uint8_t* p = bytes.data() + 12 * block;
            const std::uint32_t a = p[0] | p[1] << 8 | p[2] << 16, b = p[3] | p[4] << 8 | p[5] << 16;
            std::vector<std::uint32_t> levels;
            for (std::uint32_t w = 0; w < 8; ++w) {
                if (a > b && w == 7) break;
                levels.push_back(a <= b ? a + ((b - a) * w + 3) / 7 : b + ((a - b) * w + 3) / 6);
            }
            const int bx = int(block % 16) * 4, by = int(block / 16) * 4;
            for (int i = 0; i < 16; ++i) {
                const float d = in.at(bx + i % 4, by + i / 4);
                if (is_background(d, c)) continue;
                const auto v = depth_to_level(d, c, u24_max);
                const auto got = depth_to_level(out.at(bx + i % 4, by + i / 4), c, u24_max);
                std::uint32_t best = UINT32_MAX;
                for (auto l : levels) best = std::min(best, l > v ? l - v : v - l);
                ASSERT_EQ(got > v ? got - v : v - got, best);
            }
        }
    }
}

TEST(DepthQuant, FastKernelsMatchTheReferenceExactly) {
    std::mt19937 rng(99);
    for (auto kind : kinds)
        for (auto c : conventions)
            for (auto [w, h] : {std::pair{256, 256}, {17, 33}, {1, 1}, {1023, 3}}) {
                for (double share : {0.0, 0.3, 1.0, -1.0}) {
                    auto in = random_depth(w, h, c, std::max(share, 0.0), rng);
                    if (share == 0.3) {  // smooth surfaces
                        in = surface_depth(w, h, c);
                        in.at(0, 0) = std::nanf("");
                    }
                    if (share < 0) in = small_span_depth(w, h, kind, c, rng);
                    std::vector<std::uint8_t> fast(quant_encoded_size(w, h)), slow(fast.size());
                    quant_encode(kind, in.view(), c, fast);
                    reference::quant_encode(kind, in.view(), c, slow);
                    ASSERT_EQ(fast, slow) << name_of(kind) << " " << depth_kernel_name() << " " << w << "x" << h;
                }
                // Arbitrary bytes, not only what our encoder writes, must decode identically.
                std::vector<std::uint8_t> noise(quant_encoded_size(w, h));
                for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
                Image<float> fast_out(w, h), slow_out(w, h);
                ASSERT_TRUE(quant_decode(kind, noise, c, fast_out.view()));
                ASSERT_TRUE(reference::quant_decode(kind, noise, c, slow_out.view()));
                for (std::size_t i = 0; i < fast_out.size(); ++i)
                    ASSERT_EQ(std::bit_cast<std::uint32_t>(fast_out.data()[i]), std::bit_cast<std::uint32_t>(slow_out.data()[i]))
                        << name_of(kind);
            }
}

namespace {

// Depths where rounding to a level comes closest to a tie, (k + ½)/max and its
// float neighbours, over the whole range, with every special value among them.
std::vector<float> rounding_edge_depths(std::uint32_t max_level, std::mt19937& rng) {
    std::vector<float> out = {0.0f, -0.0f, 1.0f, std::nextafter(1.0f, 0.0f), std::numeric_limits<float>::min(),
                              std::numeric_limits<float>::denorm_min(), 1e-40f, std::nanf(""), std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(), 2.0f, -1.0f, 0.5f / float(max_level), 0.25f,
                              0.5f};  // 0.5 is the one exact tie: d·max + ½ is a whole number
    std::uniform_int_distribution<std::uint32_t> level(0, max_level - 1);
    for (int i = 0; i < 3000; ++i) {
        const std::uint32_t k = i < 64 ? std::uint32_t(i) : (i < 128 ? max_level - 1 - std::uint32_t(i - 64) : level(rng));
        float d = static_cast<float>((k + 0.5) / max_level);
        for (int step = 0; step < 3; ++step) d = std::nextafter(d, 0.0f);
        for (int step = 0; step < 7; ++step, d = std::nextafter(d, 2.0f)) out.push_back(d);
        out.push_back(static_cast<float>(double(k) / max_level));
    }
    return out;
}

// One 4×4 block per depth, every pixel of it that depth: QUANT's end point a is then the depth's level.
Image<float> constant_blocks(const std::vector<float>& depths) {
    const int blocks_x = 64, blocks_y = int((depths.size() + blocks_x - 1) / blocks_x);
    Image<float> img(blocks_x * 4, blocks_y * 4, 0.5f);
    for (std::size_t i = 0; i < depths.size(); ++i)
        for (int r = 0; r < 4; ++r)
            for (int col = 0; col < 4; ++col) img.at(int(i % blocks_x) * 4 + col, int(i / blocks_x) * 4 + r) = depths[i];
    return img;
}

}  // namespace

TEST(DepthLevels, FastKernelsMapEveryRoundingEdgeAsTheReference) {
    std::mt19937 rng(17);
    for (auto c : conventions) {
        // U24: every pixel's level is on the wire; 37 columns leave a tail after the vector loop in every row.
        const auto edges24 = rounding_edge_depths(u24_max, rng);
        Image<float> tile(37, int((edges24.size() + 36) / 37), 0.25f);
        std::copy(edges24.begin(), edges24.end(), tile.data());
        std::vector<std::uint8_t> fast(tile.size() * 3), slow(fast.size());
        u24_encode(tile.view(), c, fast);
        reference::u24_encode(tile.view(), c, slow);
        ASSERT_EQ(fast, slow) << "U24 " << depth_kernel_name();
        // QUANT24 and QUANT16: constant blocks put each depth's level in the block's end points.
        for (auto kind : kinds) {
            const auto blocks = constant_blocks(rounding_edge_depths(max_of(kind), rng));
            std::vector<std::uint8_t> q_fast(quant_encoded_size(blocks.width(), blocks.height())), q_slow(q_fast.size());
            quant_encode(kind, blocks.view(), c, q_fast);
            reference::quant_encode(kind, blocks.view(), c, q_slow);
            ASSERT_EQ(q_fast, q_slow) << name_of(kind);
        }
    }
}

TEST(U24, FastKernelsMatchTheReferenceExactly) {
    std::mt19937 rng(23);
    for (auto c : conventions)
        for (auto [w, h] : {std::pair{256, 256}, {17, 33}, {1, 1}, {9, 2}, {1023, 3}}) {
            const auto in = random_depth(w, h, c, 0.3, rng);
            const std::size_t bytes = std::size_t(w) * h * 3;
            std::vector<std::uint8_t> fast(bytes + 8, 0xa5), slow(bytes);
            u24_encode(in.view(), c, std::span(fast).first(bytes));
            reference::u24_encode(in.view(), c, slow);
            ASSERT_TRUE(std::equal(slow.begin(), slow.end(), fast.begin())) << w << "x" << h;
            for (std::size_t i = bytes; i < fast.size(); ++i) ASSERT_EQ(fast[i], 0xa5) << "wrote past its w·h·3 bytes";
            // A strided sub-view decodes the same too, and only inside itself.
            std::vector<std::uint8_t> noise(bytes);
            for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
            Image<float> fast_out(w + 5, h, -3.0f), slow_out(w, h);
            ASSERT_TRUE(u24_decode(noise, fast_out.view().sub(0, 0, w, h)));
            ASSERT_TRUE(reference::u24_decode(noise, slow_out.view()));
            for (int y = 0; y < h; ++y) {
                for (int x = 0; x < w; ++x)
                    ASSERT_EQ(std::bit_cast<std::uint32_t>(fast_out.at(x, y)), std::bit_cast<std::uint32_t>(slow_out.at(x, y)));
                for (int x = w; x < w + 5; ++x) ASSERT_EQ(fast_out.at(x, y), -3.0f);
            }
        }
}

TEST(DepthQuant, AllBackgroundBlockIsTheCanonicalPattern) {
    for (auto c : conventions) {
        Image<float> in(4, 4, far_depth(c));
        std::vector<std::uint8_t> q24(12), q16(12);
        quant_encode(QuantKind::q24, in.view(), c, q24);
        quant_encode(QuantKind::q16, in.view(), c, q16);
        EXPECT_EQ(q24, (std::vector<std::uint8_t>{0xff, 0xff, 0xff, 0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}));
        EXPECT_EQ(q16, (std::vector<std::uint8_t>{0xff, 0xff, 0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}));
    }
}

TEST(U24, RoundTripWithinHalfALevel) {
    std::mt19937 rng(1);
    for (auto c : conventions) {
        const auto in = random_depth(33, 17, c, 0.3, rng);
        std::vector<std::uint8_t> bytes(33u * 17 * 3 + 1, 0xa5);
        u24_encode(in.view(), c, std::span(bytes).first(33u * 17 * 3));
        ASSERT_EQ(bytes.back(), 0xa5) << "wrote past its w·h·3 bytes";
        Image<float> out(33, 17);
        ASSERT_TRUE(u24_decode(std::span(bytes).first(33u * 17 * 3), out.view()));
        expect_background_exact(in, out, c, "U24");
        for (std::size_t i = 0; i < in.size(); ++i)
            if (!is_background(in.data()[i], c)) {
                EXPECT_LE(std::abs(double(out.data()[i]) - in.data()[i]), 0.5 / u24_max + 6e-8);
            }
    }
}
