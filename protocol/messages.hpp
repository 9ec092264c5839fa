#pragma once
// One type per HRR/1 message (PROTOCOL.md §3). Plain values: no I/O, no
// validation here (see message_validation.hpp), no wire layout (message_codec.hpp).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/math/mat4.hpp"
#include "protocol/error.hpp"
#include "protocol/tile_bytes.hpp"

namespace hrr::protocol {

constexpr std::uint8_t protocol_version = 1;
constexpr std::array<std::uint8_t, 4> magic = {'H', 'R', 'R', '1'};
constexpr std::size_t header_size = 16;
constexpr std::uint32_t default_max_payload = 64u << 20;
// Below this a peer could not carry one 64×64 RGBA tile; announcing less is refused.
constexpr std::uint32_t min_max_payload = 64u << 10;
constexpr std::size_t max_string_bytes = 1024;
constexpr std::uint16_t max_views = 64;
constexpr std::uint16_t max_view_extent = 16384;
constexpr std::uint8_t max_lights = 8;
constexpr std::uint16_t max_parameters = 256;
constexpr std::size_t max_parameter_name_bytes = 64;

enum class MessageType : std::uint8_t {
    hello = 0x01,
    error = 0x02,
    ping = 0x03,
    pong = 0x04,
    bye = 0x05,
    view_request = 0x10,
    codec_settings = 0x11,
    lights = 0x12,
    animation = 0x13,
    variant = 0x14,
    bounds_request = 0x15,
    parameter = 0x16,
    pointer = 0x17,
    bounds = 0x20,
    frame_begin = 0x21,
    tile = 0x22,
    frame_end = 0x23,
    animation_info = 0x24,
    variant_info = 0x25,
    parameter_info = 0x26,
};

bool is_known_type(std::uint8_t type);
const char* to_string(MessageType type);

enum class Role : std::uint8_t { server = 1, client = 2 };
enum class Eye : std::uint8_t { middle = 0, left = 1, right = 2 };
enum class DepthConvention : std::uint8_t { standard = 0, reversed = 1 };
enum class DepthRange : std::uint8_t { minus_one_to_one = 0, zero_to_one = 1 };
enum class Layer : std::uint8_t { color = 0, depth = 1 };
enum class Entropy : std::uint8_t { none = 0, lz4 = 1, zstd = 2 };
enum class JpegSubsampling : std::uint8_t { s444 = 0, s422 = 1, s420 = 2 };

enum class Codec : std::uint8_t {
    rgba8 = 0,
    jpeg = 1,
    f32 = 2,
    u24 = 3,
    quant24 = 4,
    quant16 = 5,
    zfp = 6,
};
constexpr std::uint8_t codec_count = 7;
constexpr std::uint32_t all_codecs_mask = (1u << codec_count) - 1;
bool codec_fits_layer(Codec codec, Layer layer);
const char* to_string(Codec codec);

namespace tile_flag {
constexpr std::uint8_t background = 1u << 0;
constexpr std::uint8_t unchanged = 1u << 1;
constexpr std::uint8_t all = background | unchanged;
}  // namespace tile_flag

using math::Mat4;

struct ViewSpec {
    std::uint16_t view_id = 0;
    Eye eye = Eye::middle;
    DepthConvention depth_convention = DepthConvention::standard;
    DepthRange depth_range = DepthRange::minus_one_to_one;
    std::uint16_t width = 0;
    std::uint16_t height = 0;
    Mat4 model = math::identity();
    Mat4 view = math::identity();
    Mat4 projection = math::identity();
    Mat4 head = math::identity();
    bool operator==(const ViewSpec&) const = default;
};

struct Hello {
    Role role = Role::client;
    std::uint16_t min_version = 1;
    std::uint16_t max_version = 1;
    std::uint32_t codec_caps = all_codecs_mask;
    std::uint32_t max_payload = default_max_payload;
    std::string software;
    bool operator==(const Hello&) const = default;
};

struct Error {
    ErrorCode code = ErrorCode::malformed_payload;
    std::string text;
    bool operator==(const Error&) const = default;
};

struct Ping {
    std::uint64_t nonce = 0;
    std::uint64_t sender_time_ns = 0;
    bool operator==(const Ping&) const = default;
};

struct Pong {
    std::uint64_t nonce = 0;
    std::uint64_t sender_time_ns = 0;
    std::uint64_t replier_time_ns = 0;
    bool operator==(const Pong&) const = default;
};

struct Bye {
    std::uint16_t reason = 0;
    bool operator==(const Bye&) const = default;
};

struct ViewRequest {
    std::uint64_t request_id = 0;
    std::uint64_t client_time_ns = 0;
    std::int32_t timestep = -1;
    std::vector<ViewSpec> views;
    bool operator==(const ViewRequest&) const = default;
};

// Defaults are what a server uses until the client's first CODEC_SETTINGS:
// lossless codecs every peer decodes, and no tile flags, since none was allowed yet.
struct CodecSettings {
    Codec color_codec = Codec::rgba8;
    Entropy color_entropy = Entropy::none;
    std::uint8_t jpeg_quality = 90;
    JpegSubsampling jpeg_subsampling = JpegSubsampling::s444;
    Codec depth_codec = Codec::f32;
    Entropy depth_entropy = Entropy::none;
    std::uint8_t tile_flags_allowed = 0;
    double zfp_parameter = 16.0;
    std::uint16_t tile_size = 256;
    bool operator==(const CodecSettings&) const = default;
};

struct Light {
    bool enabled = false;
    std::array<float, 4> position{};
    std::array<float, 4> ambient{};
    std::array<float, 4> diffuse{};
    std::array<float, 4> specular{};
    std::array<float, 3> spot_direction{};
    float spot_exponent = 0.0f;
    float spot_cutoff = 180.0f;
    std::array<float, 3> attenuation{1.0f, 0.0f, 0.0f};
    bool operator==(const Light&) const = default;
};

// PROTOCOL.md's default light (and CONFIG.md's `scene.lights: "head"`): a white point light
// (ambient 0.1, diffuse 0.9, specular 0.3) at `position` in room coordinates.
Light point_light_at(const std::array<double, 3>& position);

struct Lights {
    std::vector<Light> lights;
    bool operator==(const Lights&) const = default;
};

struct Animation {
    std::int32_t timestep = 0;
    bool operator==(const Animation&) const = default;
};

struct Variant {
    std::string name;
    bool visible = true;
    bool operator==(const Variant&) const = default;
};

struct BoundsRequest {
    bool operator==(const BoundsRequest&) const = default;
};

// PROTOCOL.md "Parameters": what a value means depends on its kind; value[0]
// carries it except for a plane (a, b, c, d).
enum class ParameterKind : std::uint8_t { boolean = 0, integer = 1, floating = 2, plane = 3, choice = 4 };
const char* to_string(ParameterKind kind);
using ParameterValue = std::array<double, 4>;

struct Parameter {
    std::uint16_t parameter_id = 0;
    ParameterValue value{};
    bool operator==(const Parameter&) const = default;
};

struct Pointer {
    std::uint8_t pointer_id = 0;
    std::uint32_t buttons = 0;
    std::array<double, 2> axes{};
    Mat4 pointer_to_scene = math::identity();
    bool operator==(const Pointer&) const = default;
};

struct Bounds {
    std::array<double, 3> center{};
    double radius = 0.0;
    std::uint32_t modification_count = 0;
    bool operator==(const Bounds&) const = default;
};

struct FrameView {
    ViewSpec spec;
    std::array<float, 4> background{0.0f, 0.0f, 0.0f, 0.0f};
    std::uint16_t tiles_x = 1;
    std::uint16_t tiles_y = 1;
    bool operator==(const FrameView&) const = default;
};

struct FrameBegin {
    std::uint64_t frame_id = 0;
    std::uint64_t request_id = 0;
    std::uint64_t client_time_ns = 0;
    std::int32_t timestep = -1;
    std::uint32_t modification_count = 0;
    std::vector<FrameView> views;
    bool operator==(const FrameBegin&) const = default;
};

struct Tile {
    std::uint64_t frame_id = 0;
    std::uint16_t view_id = 0;
    Layer layer = Layer::color;
    Codec codec = Codec::rgba8;
    Entropy entropy = Entropy::none;
    std::uint8_t tile_flags = 0;
    JpegSubsampling jpeg_subsampling = JpegSubsampling::s444;
    std::uint16_t x = 0;
    std::uint16_t y = 0;
    std::uint16_t w = 0;
    std::uint16_t h = 0;
    std::uint32_t raw_size = 0;
    TileBytes data;  // room before it for a cluster head (tile_bytes.hpp)
    bool operator==(const Tile&) const = default;
};

struct FrameEnd {
    std::uint64_t frame_id = 0;
    std::uint32_t tile_count = 0;
    float render_ms = 0.0f;
    float composite_ms = 0.0f;
    float encode_ms = 0.0f;
    bool operator==(const FrameEnd&) const = default;
};

struct AnimationInfo {
    std::uint32_t timestep_count = 0;
    std::int32_t current = -1;
    bool operator==(const AnimationInfo&) const = default;
};

struct VariantInfo {
    std::string name;
    bool visible = true;
    bool operator==(const VariantInfo&) const = default;
};

// parameter_count 0 (with id 0, kind boolean and an empty name) says "no parameters".
struct ParameterInfo {
    std::uint16_t parameter_id = 0;
    std::uint16_t parameter_count = 0;
    ParameterKind kind = ParameterKind::boolean;
    double min = 0.0;
    double max = 0.0;
    ParameterValue value{};
    std::string name;
    std::string label;
    std::string choices;  // kind choice: the labels, separated by '\n'
    bool operator==(const ParameterInfo&) const = default;
};

using Message = std::variant<Hello, Error, Ping, Pong, Bye, ViewRequest, CodecSettings, Lights, Animation,
                             Variant, BoundsRequest, Parameter, Pointer, Bounds, FrameBegin, Tile, FrameEnd,
                             AnimationInfo, VariantInfo, ParameterInfo>;

MessageType type_of(const Message& message);

// The role that may send a message of this type; nullopt for both directions.
std::optional<Role> sender_role(MessageType type);

}  // namespace hrr::protocol
