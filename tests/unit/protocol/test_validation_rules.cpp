// One failing input per validation rule of PROTOCOL.md §2–§4, each asserting
// the §5 code. Inputs are valid encodings with one field patched, or payloads
// written by hand, so that the encoder's own checks cannot hide a decoder gap.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>

#include "protocol/message_codec.hpp"
#include "protocol/parameter_rules.hpp"
#include "protocol/stream_decoder.hpp"
#include "protocol/wire_format.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::protocol;
using namespace hrr::test;

namespace {

std::vector<std::uint8_t> with_header(MessageType type, const std::vector<std::uint8_t>& payload, std::uint32_t seq = 0) {
    std::vector<std::uint8_t> out(header_size);
    write_header({static_cast<std::uint8_t>(type), 0, static_cast<std::uint32_t>(payload.size()), seq},
                 std::span<std::uint8_t, header_size>(out.data(), header_size));
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
}

DecodeStep decode_all(const std::vector<std::uint8_t>& bytes, std::uint32_t max_payload = default_max_payload) {
    StreamDecoder decoder(max_payload);
    std::span<const std::uint8_t> input(bytes);
    DecodeStep step = NeedMoreBytes{};
    while (!input.empty()) {
        step = decoder.decode(input);
        if (!std::holds_alternative<Message>(step) && !std::holds_alternative<SkippedUnknown>(step)) break;
    }
    return step;
}

ErrorCode error_of(const std::vector<std::uint8_t>& bytes) {
    auto step = decode_all(bytes);
    if (auto* e = std::get_if<ProtocolError>(&step)) return e->code;
    ADD_FAILURE() << "expected an error, the input was accepted";
    return ErrorCode::shutting_down;
}

template <class T>
void patch(std::vector<std::uint8_t>& bytes, std::size_t payload_offset, T value) {
    std::vector<std::uint8_t> field;
    WireWriter w(field);
    if constexpr (std::is_same_v<T, double>)
        w.f64(value);
    else if constexpr (std::is_same_v<T, float>)
        w.f32(value);
    else if constexpr (sizeof(T) == 1)
        w.u8(static_cast<std::uint8_t>(value));
    else if constexpr (sizeof(T) == 2)
        w.u16(static_cast<std::uint16_t>(value));
    else if constexpr (sizeof(T) == 4)
        w.u32(static_cast<std::uint32_t>(value));
    else
        w.u64(static_cast<std::uint64_t>(value));
    std::copy(field.begin(), field.end(), bytes.begin() + static_cast<std::ptrdiff_t>(header_size + payload_offset));
}

void set_payload_size(std::vector<std::uint8_t>& bytes, std::uint32_t size) {
    for (int i = 0; i < 4; ++i) bytes[8 + i] = static_cast<std::uint8_t>(size >> (8 * i));
}

// Payload offsets in VIEW_REQUEST of the first ViewSpec's fields.
constexpr std::size_t vr_spec = 22;
constexpr std::size_t vr_eye = vr_spec + 2, vr_convention = vr_spec + 3, vr_range = vr_spec + 4;
constexpr std::size_t vr_width = vr_spec + 8, vr_height = vr_spec + 10;
constexpr std::size_t vr_model = vr_spec + 12, vr_view = vr_model + 128, vr_projection = vr_view + 128, vr_head = vr_projection + 128;

std::vector<std::uint8_t> view_request() { return encode(ViewRequest{1, 0, -1, {simple_view(0, 64, 64)}}, 0); }
std::vector<std::uint8_t> settings_bytes() {
    CodecSettings s;
    return encode(s, 0);
}
std::vector<std::uint8_t> tile_bytes() { return encode(raw_color_tile(1, 0, 0, 0, 4, 4), 0); }
std::vector<std::uint8_t> frame_begin_bytes() { return encode(frame_for(1, 1, simple_view(0, 64, 64), 1, 1), 0); }
// FRAME_BEGIN payload offsets: the view's ViewSpec starts at 34, background after its 524 bytes.
constexpr std::size_t fb_background = 34 + 524, fb_tiles_x = fb_background + 16, fb_tiles_y = fb_tiles_x + 2;

}  // namespace

// ---- §2 header --------------------------------------------------------------

TEST(HeaderRules, BadMagicIs1) {
    auto b = encode(Ping{}, 0);
    b[3] = '2';
    EXPECT_EQ(error_of(b), ErrorCode::bad_magic);
}

TEST(HeaderRules, UnsupportedVersionIs2) {
    auto b = encode(Ping{}, 0);
    b[4] = 2;
    EXPECT_EQ(error_of(b), ErrorCode::unsupported_version);
}

TEST(HeaderRules, NonZeroFlagsIs6) {
    auto b = encode(Ping{}, 0);
    b[6] = 1;
    EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
}

TEST(HeaderRules, SequenceGapIs3) {
    auto b = encode(Ping{}, 0);
    auto second = encode(Ping{}, 2);  // 1 expected
    b.insert(b.end(), second.begin(), second.end());
    EXPECT_EQ(error_of(b), ErrorCode::bad_sequence);
}

TEST(HeaderRules, FirstSequenceMustBe0) { EXPECT_EQ(error_of(encode(Ping{}, 1)), ErrorCode::bad_sequence); }

TEST(HeaderRules, OversizeIs4BeforeAnyPayloadArrives) {
    auto b = encode(Ping{}, 0);
    b.resize(header_size);  // header only: the verdict must not wait for the payload
    b[8] = b[9] = b[10] = b[11] = 0xff;
    EXPECT_EQ(error_of(b), ErrorCode::payload_too_large);
}

TEST(HeaderRules, OwnMaxPayloadIsTheLimit) {
    const auto b = encode(Tile(raw_color_tile(1, 0, 0, 0, 128, 128)), 0);  // 64 KiB of pixels + 32
    auto step = decode_all(b, min_max_payload);
    ASSERT_TRUE(std::holds_alternative<ProtocolError>(step));
    EXPECT_EQ(std::get<ProtocolError>(step).code, ErrorCode::payload_too_large);
}

TEST(HeaderRules, TruncatedPayloadIs5) {
    auto b = encode(Ping{}, 0);
    set_payload_size(b, 8);  // payload_size 8 of 16 fields
    b.resize(header_size + 8);
    EXPECT_EQ(error_of(b), ErrorCode::malformed_payload);
}

TEST(HeaderRules, TrailingBytesAre5) {
    auto b = encode(Bye{}, 0);
    b.push_back(0);
    set_payload_size(b, 3);
    EXPECT_EQ(error_of(b), ErrorCode::malformed_payload);
}

TEST(HeaderRules, UnknownTypeIsSkippedAndCounted) {
    auto unknown = with_header(static_cast<MessageType>(0x7e), {1, 2, 3}, 0);
    auto ping = encode(Ping{5, 6}, 1);
    unknown.insert(unknown.end(), ping.begin(), ping.end());
    StreamDecoder decoder;
    std::span<const std::uint8_t> input(unknown);
    auto first = decoder.decode(input);
    ASSERT_TRUE(std::holds_alternative<SkippedUnknown>(first));
    EXPECT_EQ(std::get<SkippedUnknown>(first).type, 0x7e);
    auto second = decoder.decode(input);
    ASSERT_TRUE(std::holds_alternative<Message>(second));
    EXPECT_EQ(std::get<Message>(second), Message(Ping{5, 6}));
    EXPECT_EQ(decoder.unknown_skipped(), 1u);
}

TEST(HeaderRules, ErrorIsSticky) {
    auto b = encode(Ping{}, 0);
    b[0] = 'X';
    StreamDecoder decoder;
    std::span<const std::uint8_t> input(b);
    ASSERT_TRUE(std::holds_alternative<ProtocolError>(decoder.decode(input)));
    const auto good = encode(Ping{}, 0);
    std::span<const std::uint8_t> again(good);
    EXPECT_TRUE(std::holds_alternative<ProtocolError>(decoder.decode(again)));
}

// ---- §3 payload lengths ----------------------------------------------------------

TEST(PayloadRules, EveryMessageCutShortIs5) {
    for (const auto& c : golden_cases()) {
        auto b = encode(c.message, 0);
        if (b.size() == header_size) continue;  // BOUNDS_REQUEST has nothing to cut
        b.pop_back();
        set_payload_size(b, static_cast<std::uint32_t>(b.size() - header_size));
        EXPECT_EQ(error_of(b), ErrorCode::malformed_payload) << c.file;
    }
}

TEST(PayloadRules, EveryMessageWithATrailingByteIs5) {
    for (const auto& c : golden_cases()) {
        auto b = encode(c.message, 0);
        b.push_back(0);
        set_payload_size(b, static_cast<std::uint32_t>(b.size() - header_size));
        EXPECT_EQ(error_of(b), ErrorCode::malformed_payload) << c.file;
    }
}

TEST(PayloadRules, TileDataSizeBeyondPayloadIs5) {
    auto b = tile_bytes();
    patch<std::uint32_t>(b, 28, 65);  // 64 bytes follow
    EXPECT_EQ(error_of(b), ErrorCode::malformed_payload);
}

TEST(PayloadRules, StringLengthBeyondPayloadIs5) {
    std::vector<std::uint8_t> p;
    WireWriter w(p);
    w.u16(10);
    p.push_back('a');
    p.push_back(1);
    EXPECT_EQ(error_of(with_header(MessageType::variant, p)), ErrorCode::malformed_payload);
}

// ---- §3 enum values ----------------------------------------------------------------

TEST(EnumRules, HelloRole) {
    for (std::uint8_t role : {0, 3, 255}) {
        auto b = encode(Hello{}, 0);
        patch<std::uint8_t>(b, 0, role);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << int(role);
    }
}

TEST(EnumRules, ViewSpecEyeConventionRange) {
    for (auto [offset, value] : {std::pair{vr_eye, 3}, {vr_convention, 2}, {vr_range, 2}}) {
        auto b = view_request();
        patch<std::uint8_t>(b, offset, value);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << offset;
    }
}

TEST(EnumRules, CodecSettingsFields) {
    const std::vector<std::pair<std::size_t, int>> bad = {
        {0, 2},  // depth codec as colour codec
        {0, 7},  // unknown codec
        {1, 3},  // colour entropy
        {2, 0},   {2, 101},  // JPEG quality
        {3, 3},            // subsampling
        {4, 1},            // colour codec as depth codec
        {4, 7}, {5, 3},    // depth codec, depth entropy
        {6, 4},            // unknown tile flag
    };
    for (auto [offset, value] : bad) {
        auto b = settings_bytes();
        patch<std::uint8_t>(b, offset, value);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << offset << "=" << value;
    }
}

TEST(EnumRules, TileFields) {
    const std::vector<std::pair<std::size_t, int>> bad = {
        {10, 2},  // layer
        {11, 7},  // codec
        {11, 2},  // depth codec on a colour tile
        {12, 3},  // entropy
        {13, 4},  // unknown flag
        {14, 3},  // subsampling
    };
    for (auto [offset, value] : bad) {
        auto b = tile_bytes();
        patch<std::uint8_t>(b, offset, value);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << offset << "=" << value;
    }
}

TEST(EnumRules, BooleansAndErrorCodes) {
    auto variant = encode(Variant{"a", true}, 0);
    patch<std::uint8_t>(variant, 3, 2);
    EXPECT_EQ(error_of(variant), ErrorCode::value_out_of_range);
    auto info = encode(VariantInfo{"a", true}, 0);
    patch<std::uint8_t>(info, 3, 7);
    EXPECT_EQ(error_of(info), ErrorCode::value_out_of_range);
    Light light;
    auto lights = encode(Lights{{light}}, 0);
    patch<std::uint8_t>(lights, 1, 2);
    EXPECT_EQ(error_of(lights), ErrorCode::value_out_of_range);
    for (std::uint16_t code : {0, 13, 65535}) {
        auto e = encode(Error{ErrorCode::timeout, ""}, 0);
        patch<std::uint16_t>(e, 0, code);
        EXPECT_EQ(error_of(e), ErrorCode::value_out_of_range) << code;
    }
}

// ---- §3 counts, sizes and ranges ----------------------------------------------------

TEST(RangeRules, ViewCountZeroAndOver64) {
    for (std::uint16_t count : {0, 65, 65535}) {
        auto b = view_request();
        patch<std::uint16_t>(b, 20, count);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << count;
        auto f = frame_begin_bytes();
        patch<std::uint16_t>(f, 32, count);
        EXPECT_EQ(error_of(f), ErrorCode::value_out_of_range) << count;
    }
}

TEST(RangeRules, ZeroAndOversizedViews) {
    for (auto [offset, value] : {std::pair{vr_width, 0}, {vr_height, 0}, {vr_width, 16385}, {vr_height, 65535}}) {
        auto b = view_request();
        patch<std::uint16_t>(b, offset, value);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << offset << "=" << value;
    }
}

TEST(RangeRules, NonFiniteMatrixEntries) {
    for (std::size_t matrix : {vr_model, vr_view, vr_projection, vr_head})
        for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
            auto b = view_request();
            patch<double>(b, matrix + 8 * 5, bad);
            EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << matrix;
        }
}

TEST(RangeRules, SingularProjectionViewModel) {
    {  // a zero column in the projection
        auto b = view_request();
        for (int i = 0; i < 4; ++i) patch<double>(b, vr_projection + 8 * i, 0.0);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
    {  // a model that flattens space onto a plane: two equal rows
        auto b = view_request();
        patch<double>(b, vr_model + 8 * 1, 1.0);  // m(1,0) = 1 → row 1 = row 0
        patch<double>(b, vr_model + 8 * 5, 0.0);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
    {  // an all-zero view matrix
        auto b = view_request();
        for (int i = 0; i < 16; ++i) patch<double>(b, vr_view + 8 * i, 0.0);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
}

TEST(RangeRules, DuplicateViewIds) {
    ViewRequest r{1, 0, -1, {simple_view(4, 8, 8), simple_view(5, 8, 8)}};
    auto b = encode(r, 0);
    patch<std::uint16_t>(b, vr_spec + 524, 4);
    EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
}

TEST(RangeRules, TimestepBelowMinusOne) {
    auto b = view_request();
    patch<std::int32_t>(b, 16, -2);
    EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    auto a = encode(Animation{0}, 0);
    patch<std::int32_t>(a, 0, INT32_MIN);
    EXPECT_EQ(error_of(a), ErrorCode::value_out_of_range);
}

TEST(RangeRules, TileSizeInCodecSettings) {
    for (std::uint16_t size : {0, 48, 63, 72, 1040, 65535}) {
        auto b = settings_bytes();
        patch<std::uint16_t>(b, 16, size);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << size;
    }
    auto b = settings_bytes();
    patch<double>(b, 8, std::nan(""));
    EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
}

TEST(RangeRules, TileSizesAndData) {
    for (auto [offset, value] : {std::pair{std::size_t{20}, 0}, {22, 0}, {16, 16381}}) {
        auto b = tile_bytes();
        patch<std::uint16_t>(b, offset, value);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << offset;
    }
    {  // raw_size that does not fit RGBA8 4x4
        auto b = tile_bytes();
        patch<std::uint32_t>(b, 24, 63);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
    {  // BACKGROUND and UNCHANGED at once
        Tile t = raw_color_tile(1, 0, 0, 0, 4, 4);
        t.data.clear();
        t.raw_size = 0;
        t.tile_flags = tile_flag::background;
        auto b = encode(t, 0);
        patch<std::uint8_t>(b, 13, 3);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
    {  // a flagged tile that carries data
        auto b = tile_bytes();
        patch<std::uint8_t>(b, 13, tile_flag::background);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
    {  // entropy none, but data_size != raw_size: an LZ4 tile relabelled
        Tile t = raw_color_tile(1, 0, 0, 0, 4, 4);
        t.entropy = Entropy::lz4;
        t.data.resize(10);
        auto b = encode(t, 0);
        patch<std::uint8_t>(b, 12, 0);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range);
    }
}

TEST(RangeRules, StringsLongOrNotUtf8) {
    for (const std::string& bad : {std::string(1025, 'a'), std::string("\xc3\x28"), std::string("\xed\xa0\x80"),
                                   std::string("\xc0\xaf"), std::string("\xf4\x90\x80\x80"), std::string("ab\xe2\x82")}) {
        std::vector<std::uint8_t> p;
        WireWriter w(p);
        w.string(bad);
        w.u8(1);
        EXPECT_EQ(error_of(with_header(MessageType::variant, p)), ErrorCode::value_out_of_range) << bad.size();
    }
    std::vector<std::uint8_t> p;
    WireWriter w(p);
    w.string("");
    w.u8(1);
    EXPECT_EQ(error_of(with_header(MessageType::variant, p)), ErrorCode::value_out_of_range);
}

TEST(RangeRules, HelloLimits) {
    auto small = encode(Hello{}, 0);
    patch<std::uint32_t>(small, 10, 1024);
    EXPECT_EQ(error_of(small), ErrorCode::value_out_of_range);
    auto empty_range = encode(Hello{}, 0);
    patch<std::uint16_t>(empty_range, 2, 3);
    patch<std::uint16_t>(empty_range, 4, 2);
    EXPECT_EQ(error_of(empty_range), ErrorCode::value_out_of_range);
}

TEST(RangeRules, LightsCountAndValues) {
    std::vector<std::uint8_t> p{9};
    p.resize(1 + 9 * 97);
    EXPECT_EQ(error_of(with_header(MessageType::lights, p)), ErrorCode::value_out_of_range);
    Light light;
    auto nan_light = encode(Lights{{light}}, 0);
    patch<float>(nan_light, 2, std::nanf(""));
    EXPECT_EQ(error_of(nan_light), ErrorCode::value_out_of_range);
    auto cutoff = encode(Lights{{light}}, 0);
    patch<float>(cutoff, 2 + 4 * 19 + 4, 120.0f);
    EXPECT_EQ(error_of(cutoff), ErrorCode::value_out_of_range);
}

TEST(RangeRules, BoundsRadiusAndCenter) {
    auto negative = encode(Bounds{{0, 0, 0}, 1, 0}, 0);
    patch<double>(negative, 24, -1.0);
    EXPECT_EQ(error_of(negative), ErrorCode::value_out_of_range);
    auto nan_center = encode(Bounds{{0, 0, 0}, 1, 0}, 0);
    patch<double>(nan_center, 8, std::nan(""));
    EXPECT_EQ(error_of(nan_center), ErrorCode::value_out_of_range);
}

TEST(RangeRules, FrameBeginBackgroundAndGrid) {
    auto bg = frame_begin_bytes();
    patch<float>(bg, fb_background, 1.5f);
    EXPECT_EQ(error_of(bg), ErrorCode::value_out_of_range);
    for (auto [offset, value] : {std::pair{fb_tiles_x, 0}, {fb_tiles_y, 0}, {fb_tiles_x, 65}}) {
        auto b = frame_begin_bytes();
        patch<std::uint16_t>(b, offset, value);
        EXPECT_EQ(error_of(b), ErrorCode::value_out_of_range) << offset << "=" << value;
    }
}

TEST(RangeRules, FrameEndTimesAndAnimationInfo) {
    auto end = encode(FrameEnd{1, 0, 1, 1, 1}, 0);
    patch<float>(end, 12, -1.0f);
    EXPECT_EQ(error_of(end), ErrorCode::value_out_of_range);
    auto inf = encode(FrameEnd{1, 0, 1, 1, 1}, 0);
    patch<float>(inf, 20, std::numeric_limits<float>::infinity());
    EXPECT_EQ(error_of(inf), ErrorCode::value_out_of_range);
    auto info = encode(AnimationInfo{10, 0}, 0);
    patch<std::int32_t>(info, 4, 10);
    EXPECT_EQ(error_of(info), ErrorCode::value_out_of_range);
}

TEST(EncoderRules, RefusesToWriteInvalidMessages) {
    std::vector<std::uint8_t> out;
    ViewSpec singular = simple_view(0, 8, 8);
    singular.projection = hrr::math::Mat4{};
    EXPECT_TRUE(encode_message(ViewRequest{1, 0, -1, {singular}}, 0, out).has_value());
    EXPECT_TRUE(encode_message(Variant{std::string(2000, 'x'), true}, 0, out).has_value());
    EXPECT_TRUE(out.empty());
}

// ---- PROTOCOL.md "Parameters" and POINTER -------------------------------------

namespace {
ParameterInfo plane_info() { return ParameterInfo{0, 1, ParameterKind::plane, 0, 0, {0, 0, 0, 0}, "clip_plane", "Clip plane", ""}; }
// PARAMETER_INFO payload offsets.
constexpr std::size_t pi_count = 2, pi_kind = 4, pi_min = 6, pi_max = 14, pi_value = 22;
}  // namespace

TEST(ParameterRules, AnnouncementsKeepTheirKindsRules) {
    EXPECT_TRUE(std::holds_alternative<Message>(decode_all(encode(plane_info(), 0)))) << "a valid plane announcement is accepted";
    auto unknown_kind = encode(plane_info(), 0);
    patch<std::uint8_t>(unknown_kind, pi_kind, 5);
    EXPECT_EQ(error_of(unknown_kind), ErrorCode::value_out_of_range);
    auto plane_with_max = encode(plane_info(), 0);
    patch<double>(plane_with_max, pi_max, 1.0);
    EXPECT_EQ(error_of(plane_with_max), ErrorCode::value_out_of_range);
    auto unnormalised = encode(plane_info(), 0);
    patch<double>(unnormalised, pi_value, 2.0);
    EXPECT_EQ(error_of(unnormalised), ErrorCode::value_out_of_range);
    auto id_beyond_count = encode(plane_info(), 0);
    patch<std::uint16_t>(id_beyond_count, 0, 1);
    EXPECT_EQ(error_of(id_beyond_count), ErrorCode::value_out_of_range);
    auto too_many = encode(plane_info(), 0);
    patch<std::uint16_t>(too_many, pi_count, 257);
    EXPECT_EQ(error_of(too_many), ErrorCode::value_out_of_range);
    std::vector<std::uint8_t> out;
    for (const char* bad : {"Clip", "clip plane", "", "é"}) {
        ParameterInfo named = plane_info();
        named.name = bad;
        EXPECT_TRUE(encode_message(named, 0, out)) << bad;
    }
    ParameterInfo long_name = plane_info();
    long_name.name = std::string(65, 'a');
    EXPECT_TRUE(encode_message(long_name, 0, out));
    long_name.name = std::string(64, 'a');
    EXPECT_FALSE(encode_message(long_name, 0, out));
}

TEST(ParameterRules, EachKindsValues) {
    const ParameterInfo boolean{0, 1, ParameterKind::boolean, 0, 1, {}, "b", "", ""};
    const ParameterInfo integer{0, 1, ParameterKind::integer, -2, 5, {}, "i", "", ""};
    const ParameterInfo floating{0, 1, ParameterKind::floating, 0, 1, {}, "f", "", ""};
    const ParameterInfo choice{0, 1, ParameterKind::choice, 0, 2, {}, "c", "", "a\nb\nc"};
    const ParameterInfo plane = plane_info();
    EXPECT_FALSE(parameter_value_problem(boolean, {1, 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(boolean, {0.5, 0, 0, 0}));
    EXPECT_FALSE(parameter_value_problem(integer, {-2, 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(integer, {6, 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(integer, {1.5, 0, 0, 0}));
    EXPECT_FALSE(parameter_value_problem(floating, {0.25, 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(floating, {1.0001, 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(floating, {std::nan(""), 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(floating, {0.5, 1, 0, 0})) << "a non-zero unused component";
    EXPECT_FALSE(parameter_value_problem(choice, {2, 0, 0, 0}));
    EXPECT_TRUE(parameter_value_problem(choice, {3, 0, 0, 0}));
    EXPECT_FALSE(parameter_value_problem(plane, {0, 0, 0, 0})) << "no plane";
    EXPECT_FALSE(parameter_value_problem(plane, {0.6, 0.8, 0, -3}));
    EXPECT_TRUE(parameter_value_problem(plane, {0, 0, 0, 1})) << "a zero normal with d != 0";
    EXPECT_TRUE(parameter_value_problem(plane, {0, 0, 1.001, 0}));
    EXPECT_EQ(choice_labels(choice), (std::vector<std::string>{"a", "b", "c"}));
    ParameterInfo empty_label = choice;
    empty_label.choices = "a\n\nc";
    EXPECT_TRUE(parameter_info_problem(empty_label));
    ParameterInfo miscounted = choice;
    miscounted.max = 3;
    EXPECT_TRUE(parameter_info_problem(miscounted));
    ParameterInfo none{0, 0, ParameterKind::boolean, 0, 0, {}, "", "", ""};
    EXPECT_FALSE(parameter_info_problem(none)) << "parameter_count 0: the server has none";
    none.name = "x";
    EXPECT_TRUE(parameter_info_problem(none));
}

TEST(ParameterRules, ParameterAndPointerValues) {
    auto nan_value = encode(Parameter{0, {0, 0, 1, 0}}, 0);
    patch<double>(nan_value, 4, std::nan(""));
    EXPECT_EQ(error_of(nan_value), ErrorCode::value_out_of_range);
    auto axis = encode(Pointer{}, 0);
    patch<double>(axis, 8, 1.5);
    EXPECT_EQ(error_of(axis), ErrorCode::value_out_of_range);
    auto nan_axis = encode(Pointer{}, 0);
    patch<double>(nan_axis, 16, std::nan(""));
    EXPECT_EQ(error_of(nan_axis), ErrorCode::value_out_of_range);
    auto matrix = encode(Pointer{}, 0);
    patch<double>(matrix, 24 + 8 * 12, std::numeric_limits<double>::infinity());
    EXPECT_EQ(error_of(matrix), ErrorCode::value_out_of_range);
}
