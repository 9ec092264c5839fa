// QUANT24 and QUANT16 blocks built by hand from PROTOCOL.md §4, not from our
// encoder: each case derives its bytes in comments, then the encoder must
// write exactly them and both decoders (fast and reference) must give back the
// levels that §4's formulas give.
//
// §4 in short. A block is 12 bytes: a, b, then the weights as one little-endian
// integer whose bits k·i .. k·i+k−1 hold wᵢ (k = 3 for QUANT24, 4 for QUANT16;
// pixel i = 4·row + column).
//   a ≤ b (no background): vᵢ = a + ⌊((b − a)·wᵢ + R) / D⌋
//   a > b (background):    wᵢ = top means background, else vᵢ = b + ⌊((a − b)·wᵢ + R) / (D − 1)⌋
//                QUANT24: R = 3, D = 7, top = 7;   QUANT16: R = 7, D = 15, top = 15.
// Encoders take a = min, b = max (a = max, b = min with background) and the
// nearest weight; a tie goes to the lower level (docs/protocol-notes.md).
//
// Reading the weights: with 3-bit weights, 8 pixels make 24 bits, and those
// 24 bits written in octal are the weights w₇ w₆ … w₀ as digits; with 4-bit
// weights, the 64-bit integer in hex is w₁₅ … w₀. Each 24-bit half (QUANT24)
// or the 64-bit integer (QUANT16) is then stored little-endian.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;

namespace {

// Stands for "background of the case's convention" in the level tables below.
constexpr std::uint32_t BG = UINT32_MAX;

struct Golden {
    const char* what;
    QuantKind kind;
    DepthConvention convention;
    int w, h;
    std::vector<std::uint32_t> levels;   // input, row-major, w·h
    std::vector<std::uint8_t> bytes;     // what §4 says an encoder writes
    std::vector<std::uint32_t> decoded;  // what §4's formulas decode, row-major, w·h
};

std::uint32_t top_level(QuantKind k) { return k == QuantKind::q24 ? 0xFFFFFFu : 0xFFFFu; }
std::uint32_t background_level(const Golden& g) { return g.convention == DepthConvention::standard ? top_level(g.kind) : 0u; }
std::uint32_t resolve(const Golden& g, std::uint32_t level) { return level == BG ? background_level(g) : level; }
// §4: d = v / (2²⁴ − 1) or v / 65535, as one single-precision division (docs/protocol-notes.md).
float depth_of(const Golden& g, std::uint32_t level) {
    return static_cast<float>(resolve(g, level)) / static_cast<float>(top_level(g.kind));
}

// Every pixel at level base + offset, or background.
std::vector<std::uint32_t> offsets(std::uint32_t base, std::vector<std::uint32_t> o) {
    for (auto& v : o) v = v == BG ? BG : base + v;
    return o;
}

std::vector<Golden> golden_tiles() {
    std::vector<Golden> g;

    // ---- QUANT24 -----------------------------------------------------------------------------
    // a = 0x100000, b = a + 700: vᵢ = a + ⌊(700·wᵢ + 3) / 7⌋ = a + 100·wᵢ exactly.
    // Offsets 51, 549, 449 are nearer 100, 500, 500 - 49 away, not 51; 650 and 350 are ties → lower.
    //   weights w₀..w₇ = 0 1 2 3 4 5 6 7 → octal 76543210 = 0xFAC688 → 88 C6 FA
    //   weights w₈..w₁₅ = 7 6 5 4 3 2 1 0 → octal 01234567 = 0x053977 → 77 39 05
    g.push_back({"QUANT24, no background, span 700", QuantKind::q24, DepthConvention::standard, 4, 4,
                 offsets(0x100000, {0, 51, 200, 300, 400, 549, 650, 700, 700, 600, 500, 449, 350, 200, 100, 0}),
                 {0x00, 0x00, 0x10, 0xBC, 0x02, 0x10, 0x88, 0xC6, 0xFA, 0x77, 0x39, 0x05},
                 offsets(0x100000, {0, 100, 200, 300, 400, 500, 600, 700, 700, 600, 500, 400, 300, 200, 100, 0})});

    // a = 0x654321, b = a + 10: the rounding term matters. f(w) = ⌊(10w + 3) / 7⌋ = 0 1 3 4 6 7 9 10.
    // Offset 2 lies between 1 and 3, 5 between 4 and 6, 8 between 7 and 9: ties → the lower weight.
    //   offsets 0 1 2 3 | 4 5 6 7 | 8 9 10 10 | 0 5 8 2
    //   weights 0 1 1 2 | 3 3 4 5 | 5 6 7  7  | 0 3 5 1
    //   w₇..w₀ octal 54332110 = 0xB1B448 → 48 B4 B1;  w₁₅..w₈ octal 15307765 = 0x358FF5 → F5 8F 35
    g.push_back({"QUANT24, span 10: the +3 rounding term and ties", QuantKind::q24, DepthConvention::standard, 4, 4,
                 offsets(0x654321, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 0, 5, 8, 2}),
                 {0x21, 0x43, 0x65, 0x2B, 0x43, 0x65, 0x48, 0xB4, 0xB1, 0xF5, 0x8F, 0x35},
                 offsets(0x654321, {0, 1, 1, 3, 4, 4, 6, 7, 7, 9, 10, 10, 0, 4, 7, 1})});

    // Background (standard: 0xFFFFFF): a = max = 0x200258, b = min = 0x200000, a > b.
    // vᵢ = b + ⌊(600·wᵢ + 3) / 6⌋ = b + 100·wᵢ for wᵢ ≤ 6; wᵢ = 7 is background.
    // 250 is a tie (200 / 300) → 2; 349 → 3; 451 → 5.
    //   weights 7 0 1 2 | 6 7 7 3 | 5 5 3 7 | 7 7 2 0
    //   w₇..w₀ octal 37762107 = 0x7FE447 → 47 E4 7F;  w₁₅..w₈ octal 02777355 = 0x0BFEED → ED FE 0B
    g.push_back({"QUANT24 with background, a > b", QuantKind::q24, DepthConvention::standard, 4, 4,
                 offsets(0x200000, {BG, 0, 100, 250, 600, BG, BG, 349, 500, 451, 300, BG, BG, BG, 200, 0}),
                 {0x58, 0x02, 0x20, 0x00, 0x00, 0x20, 0x47, 0xE4, 0x7F, 0xED, 0xFE, 0x0B},
                 offsets(0x200000, {BG, 0, 100, 200, 600, BG, BG, 300, 500, 500, 300, BG, BG, BG, 200, 0})});

    // Reversed depth: background is level 0 (depth 0.0). a = 0xC00006, b = 0xC00000:
    // vᵢ = b + ⌊(6·wᵢ + 3) / 6⌋ = b + wᵢ, so the weights are the offsets, background 7.
    //   weights 0 1 2 3 | 7 4 5 6 | 6 7 7 0 | 3 3 7 1
    //   w₇..w₀ octal 65473210 = 0xD67688 → 88 76 D6;  w₁₅..w₈ octal 17330776 = 0x3DB1FE → FE B1 3D
    g.push_back({"QUANT24 reversed with background (level 0)", QuantKind::q24, DepthConvention::reversed, 4, 4,
                 offsets(0xC00000, {0, 1, 2, 3, BG, 4, 5, 6, 6, BG, BG, 0, 3, 3, BG, 1}),
                 {0x06, 0x00, 0xC0, 0x00, 0x00, 0xC0, 0x88, 0x76, 0xD6, 0xFE, 0xB1, 0x3D},
                 offsets(0xC00000, {0, 1, 2, 3, BG, 4, 5, 6, 6, BG, BG, 0, 3, 3, BG, 1})});

    // Background and one value m = 0x345678: a = m, b = m − 1, surface weight 6, background 7;
    // v = b + ⌊(1·6 + 3) / 6⌋ = b + 1 = m exactly.
    //   weights 6 7 6 7 | 7 7 7 7 | 7 7 7 7 | 7 7 7 6
    //   w₇..w₀ octal 77777676 = 0xFFFFBE → BE FF FF;  w₁₅..w₈ octal 67777777 = 0xDFFFFF → FF FF DF
    g.push_back({"QUANT24 background plus one value m", QuantKind::q24, DepthConvention::standard, 4, 4,
                 offsets(0x345678, {0, BG, 0, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, 0}),
                 {0x78, 0x56, 0x34, 0x77, 0x56, 0x34, 0xBE, 0xFF, 0xFF, 0xFF, 0xFF, 0xDF},
                 offsets(0x345678, {0, BG, 0, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, 0})});

    // m = 0 has no m − 1: a = 1, b = 0, surface weight 0; v = 0 + ⌊(1·0 + 3) / 6⌋ = 0.
    // Surface at pixels 0 and 9.
    //   w₇..w₀ octal 77777770 = 0xFFFFF8 → F8 FF FF;  w₁₅..w₈ octal 77777707 = 0xFFFFC7 → C7 FF FF
    g.push_back({"QUANT24 background plus m = 0", QuantKind::q24, DepthConvention::standard, 4, 4,
                 offsets(0, {0, BG, BG, BG, BG, BG, BG, BG, BG, 0, BG, BG, BG, BG, BG, BG}),
                 {0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF8, 0xFF, 0xFF, 0xC7, 0xFF, 0xFF},
                 offsets(0, {0, BG, BG, BG, BG, BG, BG, BG, BG, 0, BG, BG, BG, BG, BG, BG})});

    // All background: a = 0xFFFFFF, b = 0xFFFFFE, every weight 7 (48 one bits), in both conventions.
    for (auto c : {DepthConvention::standard, DepthConvention::reversed})
        g.push_back({"QUANT24 all background", QuantKind::q24, c, 4, 4, std::vector<std::uint32_t>(16, BG),
                     {0xFF, 0xFF, 0xFF, 0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, std::vector<std::uint32_t>(16, BG)});

    // A 5×3 tile: two blocks. Missing pixels repeat the nearest pixel of the tile (row 3 repeats
    // row 2; block 1's columns 1–3 repeat column x = 4); the decoder drops them.
    //   tile offsets, block 0 from 0x100000, column 4 from 0x300000:
    //     row 0:   0 100 200 300 |   0
    //     row 1: 400 500 600 700 | 300
    //     row 2: 700 600 500 400 | 700
    //   block 0: a = 0x100000, b = a + 700, v = a + 100·w as in the first case;
    //     weights 0 1 2 3 | 4 5 6 7 | 7 6 5 4 | 7 6 5 4 (row 3 = row 2)
    //     w₇..w₀ octal 76543210 = 0xFAC688 → 88 C6 FA;  w₁₅..w₈ octal 45674567 = 0x977977 → 77 79 97
    //   block 1: a = 0x300000, b = a + 700; rows 0, 300, 700, 700 → weights 0000 3333 7777 7777
    //     w₇..w₀ octal 33330000 = 0x6DB000 → 00 B0 6D;  w₁₅..w₈ octal 77777777 = 0xFFFFFF → FF FF FF
    {
        const std::uint32_t p = 0x100000, q = 0x300000;
        const std::vector<std::uint32_t> tile = {p + 0,   p + 100, p + 200, p + 300, q + 0,   p + 400, p + 500, p + 600,
                                                 p + 700, q + 300, p + 700, p + 600, p + 500, p + 400, q + 700};
        g.push_back({"QUANT24 5x3 tile: partial blocks repeat the nearest pixel", QuantKind::q24, DepthConvention::standard, 5, 3,
                     tile,
                     {0x00, 0x00, 0x10, 0xBC, 0x02, 0x10, 0x88, 0xC6, 0xFA, 0x77, 0x79, 0x97,
                      0x00, 0x00, 0x30, 0xBC, 0x02, 0x30, 0x00, 0xB0, 0x6D, 0xFF, 0xFF, 0xFF},
                     tile});
    }

    // ---- QUANT16 -----------------------------------------------------------------------------
    // a = 0x1234, b = a + 1500: vᵢ = a + ⌊(1500·wᵢ + 7) / 15⌋ = a + 100·wᵢ; pixel i gets weight i
    // (549 → 5, 650 is a tie → 6, 851 → 9). Weights in hex w₁₅..w₀: FEDCBA9876543210
    //   → 10 32 54 76 98 BA DC FE.
    g.push_back({"QUANT16, no background, span 1500", QuantKind::q16, DepthConvention::standard, 4, 4,
                 offsets(0x1234, {0, 100, 200, 300, 400, 549, 650, 700, 800, 851, 1000, 1100, 1200, 1300, 1400, 1500}),
                 {0x34, 0x12, 0x10, 0x18, 0x10, 0x32, 0x54, 0x76, 0x98, 0xBA, 0xDC, 0xFE},
                 offsets(0x1234, {0, 100, 200, 300, 400, 500, 600, 700, 800, 900, 1000, 1100, 1200, 1300, 1400, 1500})});

    // Reversed with background (level 0): a = 0x8578, b = 0x8000 (a − b = 1400):
    // vᵢ = b + ⌊(1400·wᵢ + 7) / 14⌋ = b + 100·wᵢ, weight 15 is background. 1349 → 13, 250 is a tie → 2.
    //   weights F 0 E 7 | D F 2 A | 1 2 F F | B C 4 F → hex w₁₅..w₀ F4CBFF21A2FD7E0F
    //   → 0F 7E FD A2 21 FF CB F4.
    g.push_back({"QUANT16 reversed with background", QuantKind::q16, DepthConvention::reversed, 4, 4,
                 offsets(0x8000, {BG, 0, 1400, 700, 1349, BG, 250, 1000, 100, 200, BG, BG, 1100, 1200, 400, BG}),
                 {0x78, 0x85, 0x00, 0x80, 0x0F, 0x7E, 0xFD, 0xA2, 0x21, 0xFF, 0xCB, 0xF4},
                 offsets(0x8000, {BG, 0, 1400, 700, 1300, BG, 200, 1000, 100, 200, BG, BG, 1100, 1200, 400, BG})});

    // Background at pixel 0 and m = 0x0100 elsewhere: a = m, b = m − 1, weight 14 (E), background F;
    // v = b + ⌊(1·14 + 7) / 14⌋ = m. Hex EEEEEEEEEEEEEEEF → EF EE EE EE EE EE EE EE.
    g.push_back({"QUANT16 background plus one value m", QuantKind::q16, DepthConvention::standard, 4, 4,
                 offsets(0x0100, {BG, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}),
                 {0x00, 0x01, 0xFF, 0x00, 0xEF, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE, 0xEE},
                 offsets(0x0100, {BG, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0})});

    // m = 0 at pixel 15, the rest background: a = 1, b = 0, weight 0. Hex 0FFFFFFFFFFFFFFF → FF ×7, 0F.
    g.push_back({"QUANT16 background plus m = 0", QuantKind::q16, DepthConvention::standard, 4, 4,
                 offsets(0, {BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, 0}),
                 {0x01, 0x00, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F},
                 offsets(0, {BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, 0})});

    // Reversed: the nearest surface level is 1 (0 is background), so m = 1 takes the ordinary rule:
    // a = 1, b = 0, weight 14; v = 0 + ⌊(1·14 + 7) / 14⌋ = 1. Hex FFFFFFFFFFFFFFFE → FE FF ×7.
    g.push_back({"QUANT16 reversed background plus m = 1", QuantKind::q16, DepthConvention::reversed, 4, 4,
                 offsets(0, {1, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG}),
                 {0x01, 0x00, 0x00, 0x00, 0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF},
                 offsets(0, {1, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG, BG})});

    // All background: a = 0xFFFF, b = 0xFFFE, every weight 15, in both conventions.
    for (auto c : {DepthConvention::standard, DepthConvention::reversed})
        g.push_back({"QUANT16 all background", QuantKind::q16, c, 4, 4, std::vector<std::uint32_t>(16, BG),
                     {0xFF, 0xFF, 0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, std::vector<std::uint32_t>(16, BG)});

    // A 6×1 tile: rows 1–3 of both blocks repeat row 0, block 1's columns 2–3 repeat x = 5.
    //   block 0: offsets from 0x0100: 0 1500 700 800; a = 0x0100, b = 0x06DC: v = a + 100·w
    //     → weights 0 F 7 8 in every row → hex 87F087F087F087F0 → F0 87 F0 87 F0 87 F0 87
    //   block 1: levels 0x2000, 0x2001 (span 1): f(w) = ⌊(w + 7) / 15⌋ is 0 for w ≤ 7, 1 for w ≥ 8;
    //     doubled midpoints f(k) + f(k+1) are 0 (k < 7), 1 (k = 7), 2 (k > 7); 2·1 lies above the
    //     first eight → weight 8. Rows 0 8 8 8 → hex 8880888088808880 → 80 88 80 88 80 88 80 88
    g.push_back({"QUANT16 6x1 tile: partial blocks, span 1 and the +7 rounding term", QuantKind::q16, DepthConvention::standard,
                 6, 1, {0x0100, 0x0100 + 1500, 0x0100 + 700, 0x0100 + 800, 0x2000, 0x2001},
                 {0x00, 0x01, 0xDC, 0x06, 0xF0, 0x87, 0xF0, 0x87, 0xF0, 0x87, 0xF0, 0x87,
                  0x00, 0x20, 0x01, 0x20, 0x80, 0x88, 0x80, 0x88, 0x80, 0x88, 0x80, 0x88},
                 {0x0100, 0x0100 + 1500, 0x0100 + 700, 0x0100 + 800, 0x2000, 0x2001}});
    return g;
}

Image<float> input_of(const Golden& g) {
    Image<float> img(g.w, g.h);
    for (int i = 0; i < g.w * g.h; ++i) {
        img.data()[i] = g.levels[std::size_t(i)] == BG ? far_depth(g.convention) : depth_of(g, g.levels[std::size_t(i)]);
        // The case's levels are the encoder's levels: §4's mapping v = round(d·max) gives them back.
        EXPECT_EQ(depth_to_level(img.data()[i], g.convention, top_level(g.kind)), resolve(g, g.levels[std::size_t(i)])) << g.what;
    }
    return img;
}

using Decoder = bool (*)(QuantKind, std::span<const std::uint8_t>, DepthConvention, ImageView<float>);

void expect_decodes_to_the_formula(const Golden& g, Decoder decode, const char* which) {
    Image<float> out(g.w, g.h, -1.0f);
    ASSERT_TRUE(decode(g.kind, g.bytes, g.convention, out.view())) << g.what;
    for (int i = 0; i < g.w * g.h; ++i)
        EXPECT_EQ(out.data()[i], depth_of(g, g.decoded[std::size_t(i)])) << which << " decoder, " << g.what << ", pixel " << i;
}

}  // namespace

TEST(QuantGolden, EncoderWritesTheBytesDerivedFromTheSpec) {
    for (const Golden& g : golden_tiles()) {
        ASSERT_EQ(g.bytes.size(), quant_encoded_size(g.w, g.h)) << g.what;
        const auto in = input_of(g);
        std::vector<std::uint8_t> fast(g.bytes.size()), plain(g.bytes.size());
        quant_encode(g.kind, in.view(), g.convention, fast);
        reference::quant_encode(g.kind, in.view(), g.convention, plain);
        EXPECT_EQ(fast, g.bytes) << g.what;
        EXPECT_EQ(plain, g.bytes) << g.what << " (reference)";
    }
}

TEST(QuantGolden, DecodersGiveTheLevelsOfTheSpecsFormulas) {
    for (const Golden& g : golden_tiles()) {
        expect_decodes_to_the_formula(g, quant_decode, "fast");
        expect_decodes_to_the_formula(g, reference::quant_decode, "reference");
    }
}
