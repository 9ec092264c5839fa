#include "tests/support/protocol_samples.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/math/camera.hpp"
#include "protocol/message_codec.hpp"

namespace hrr::test {

using namespace protocol;

ViewSpec golden_view_spec() {
    ViewSpec s;
    s.view_id = 3;
    s.eye = Eye::left;
    s.depth_convention = DepthConvention::reversed;
    s.depth_range = DepthRange::zero_to_one;
    s.width = 1920;
    s.height = 1080;
    s.model = math::identity();
    s.view = math::identity();
    s.view[14] = -5.0;
    s.projection = {1.5, 0, 0, 0, 0, 2, 0, 0, 0, 0, -1.25, -1, 0, 0, -2.25, 0};
    s.head = math::identity();
    s.head[13] = 1.75;
    return s;
}

std::vector<GoldenCase> golden_cases() {
    std::vector<GoldenCase> cases;
    cases.push_back({"hello", 0, Hello{Role::client, 1, 1, 0x7f, 64u << 20, "hrr-gateway/0.1"}});
    cases.push_back({"error", 7, Error{ErrorCode::value_out_of_range, "tile outside view"}});
    cases.push_back({"ping", 1, Ping{0x0123456789abcdefULL, 1000000000ULL}});
    cases.push_back({"pong", 2, Pong{0x0123456789abcdefULL, 1000000000ULL, UINT64_MAX}});
    cases.push_back({"bye", 3, Bye{0}});
    cases.push_back({"view_request", 1, ViewRequest{42, 123456789, -1, {golden_view_spec()}}});
    CodecSettings settings;
    settings.color_codec = Codec::jpeg;
    settings.color_entropy = Entropy::none;
    settings.jpeg_quality = 90;
    settings.jpeg_subsampling = JpegSubsampling::s444;
    settings.depth_codec = Codec::quant24;
    settings.depth_entropy = Entropy::lz4;
    settings.tile_flags_allowed = tile_flag::all;
    settings.zfp_parameter = 16.0;
    settings.tile_size = 256;
    cases.push_back({"codec_settings", 2, settings});
    Light headlight;
    headlight.enabled = true;
    headlight.position = {0, 0, 1, 0};
    headlight.ambient = {0.25f, 0.25f, 0.25f, 1};
    headlight.diffuse = {1, 1, 1, 1};
    headlight.specular = {0.5f, 0.5f, 0.5f, 1};
    headlight.spot_direction = {0, 0, -1};
    headlight.spot_exponent = 0;
    headlight.spot_cutoff = 180;
    headlight.attenuation = {1, 0, 0};
    cases.push_back({"lights", 3, Lights{{headlight}}});
    cases.push_back({"animation", 4, Animation{17}});
    cases.push_back({"variant", 5, Variant{"wheels", false}});
    cases.push_back({"bounds_request", 6, BoundsRequest{}});
    cases.push_back({"bounds", 1, Bounds{{1.5, -2.0, 0.25}, 10.0, 5}});
    cases.push_back({"frame_begin", 2, FrameBegin{7, 42, 123456789, -1, 5, {FrameView{golden_view_spec(), {0, 0, 0, 1}, 8, 5}}}});
    Tile tile;
    tile.frame_id = 7;
    tile.view_id = 3;
    tile.layer = Layer::color;
    tile.codec = Codec::rgba8;
    tile.x = 16;
    tile.y = 32;
    tile.w = 2;
    tile.h = 1;
    tile.raw_size = 8;
    tile.data = {0x11, 0x22, 0x33, 0xff, 0x44, 0x55, 0x66, 0xff};
    cases.push_back({"tile", 3, tile});
    cases.push_back({"frame_end", 4, FrameEnd{7, 80, 12.5f, 0.75f, 3.25f}});
    cases.push_back({"animation_info", 5, AnimationInfo{100, 17}});
    cases.push_back({"variant_info", 6, VariantInfo{"wheels", true}});
    cases.push_back({"parameter", 7, Parameter{0, {0, 0, 1, -0.5}}});
    cases.push_back({"pointer", 8, Pointer{0, 5, {0.5, -1.0}, math::translation(0.25, 1.5, -2)}});
    cases.push_back({"parameter_info", 9,
                     ParameterInfo{1, 2, ParameterKind::choice, 0, 2, {1, 0, 0, 0}, "shading", "Shading", "flat\nsmooth\nnormals"}});
    return cases;
}

std::filesystem::path test_data_dir() { return std::filesystem::path(HRR_TEST_DATA_DIR); }

std::vector<std::uint8_t> read_hex_file(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path.string());
    std::vector<std::uint8_t> bytes;
    std::string line;
    while (std::getline(in, line)) {
        line = line.substr(0, line.find('#'));
        std::string digits;
        for (char c : line)
            if (!std::isspace(static_cast<unsigned char>(c))) digits += c;
        if (digits.size() % 2 != 0) throw std::runtime_error("odd number of hex digits in " + path.string());
        for (std::size_t i = 0; i < digits.size(); i += 2)
            bytes.push_back(static_cast<std::uint8_t>(std::stoul(digits.substr(i, 2), nullptr, 16)));
    }
    return bytes;
}

double gl_window_depth(double z, double n, double f) { return 0.5 * ((f + n) / (f - n) - 2 * f * n / ((f - n) * z)) + 0.5; }

ViewSpec simple_view(std::uint16_t id, std::uint16_t width, std::uint16_t height) {
    ViewSpec s;
    s.view_id = id;
    s.width = width;
    s.height = height;
    s.view = math::translation(0, 0, -5);
    s.projection = math::perspective(60.0, double(width) / height, 0.1, 100.0);
    return s;
}

FrameBegin frame_for(std::uint64_t frame_id, std::uint64_t request_id, const ViewSpec& view, std::uint16_t tiles_x,
                     std::uint16_t tiles_y) {
    FrameBegin b;
    b.frame_id = frame_id;
    b.request_id = request_id;
    b.views = {FrameView{view, {0, 0, 0, 1}, tiles_x, tiles_y}};
    return b;
}

Tile raw_color_tile(std::uint64_t frame_id, std::uint16_t view_id, std::uint16_t x, std::uint16_t y, std::uint16_t w,
                    std::uint16_t h) {
    Tile t;
    t.frame_id = frame_id;
    t.view_id = view_id;
    t.layer = Layer::color;
    t.codec = Codec::rgba8;
    t.x = x;
    t.y = y;
    t.w = w;
    t.h = h;
    t.raw_size = std::uint32_t{w} * h * 4;
    t.data.assign(t.raw_size, 0x80);
    return t;
}

std::vector<std::uint8_t> encode(const Message& m, std::uint32_t sequence) {
    std::vector<std::uint8_t> out;
    if (auto e = encode_message(m, sequence, out)) throw std::runtime_error("encode failed: " + e->text);
    return out;
}

}  // namespace hrr::test
