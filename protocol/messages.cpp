#include "protocol/messages.hpp"

namespace hrr::protocol {

bool is_known_type(std::uint8_t type) {
    switch (static_cast<MessageType>(type)) {
        case MessageType::hello:
        case MessageType::error:
        case MessageType::ping:
        case MessageType::pong:
        case MessageType::bye:
        case MessageType::view_request:
        case MessageType::codec_settings:
        case MessageType::lights:
        case MessageType::animation:
        case MessageType::variant:
        case MessageType::bounds_request:
        case MessageType::parameter:
        case MessageType::pointer:
        case MessageType::parameter_info:
        case MessageType::bounds:
        case MessageType::frame_begin:
        case MessageType::tile:
        case MessageType::frame_end:
        case MessageType::animation_info:
        case MessageType::variant_info: return true;
    }
    return false;
}

const char* to_string(MessageType type) {
    switch (type) {
        case MessageType::hello: return "HELLO";
        case MessageType::error: return "ERROR";
        case MessageType::ping: return "PING";
        case MessageType::pong: return "PONG";
        case MessageType::bye: return "BYE";
        case MessageType::view_request: return "VIEW_REQUEST";
        case MessageType::codec_settings: return "CODEC_SETTINGS";
        case MessageType::lights: return "LIGHTS";
        case MessageType::animation: return "ANIMATION";
        case MessageType::variant: return "VARIANT";
        case MessageType::bounds_request: return "BOUNDS_REQUEST";
        case MessageType::parameter: return "PARAMETER";
        case MessageType::pointer: return "POINTER";
        case MessageType::parameter_info: return "PARAMETER_INFO";
        case MessageType::bounds: return "BOUNDS";
        case MessageType::frame_begin: return "FRAME_BEGIN";
        case MessageType::tile: return "TILE";
        case MessageType::frame_end: return "FRAME_END";
        case MessageType::animation_info: return "ANIMATION_INFO";
        case MessageType::variant_info: return "VARIANT_INFO";
    }
    return "unknown";
}

bool codec_fits_layer(Codec codec, Layer layer) {
    switch (codec) {
        case Codec::rgba8:
        case Codec::jpeg: return layer == Layer::color;
        case Codec::f32:
        case Codec::u24:
        case Codec::quant24:
        case Codec::quant16:
        case Codec::zfp: return layer == Layer::depth;
    }
    return false;
}

const char* to_string(Codec codec) {
    switch (codec) {
        case Codec::rgba8: return "RGBA8";
        case Codec::jpeg: return "JPEG";
        case Codec::f32: return "F32";
        case Codec::u24: return "U24";
        case Codec::quant24: return "QUANT24";
        case Codec::quant16: return "QUANT16";
        case Codec::zfp: return "ZFP";
    }
    return "unknown";
}

const char* to_string(ParameterKind kind) {
    switch (kind) {
        case ParameterKind::boolean: return "bool";
        case ParameterKind::integer: return "integer";
        case ParameterKind::floating: return "float";
        case ParameterKind::plane: return "plane";
        case ParameterKind::choice: return "choice";
    }
    return "unknown";
}

namespace {
template <class T>
struct TypeOf;
#define HRR_TYPE_OF(Struct, Enum) \
    template <>                   \
    struct TypeOf<Struct> {       \
        static constexpr MessageType value = MessageType::Enum; \
    };
HRR_TYPE_OF(Hello, hello)
HRR_TYPE_OF(Error, error)
HRR_TYPE_OF(Ping, ping)
HRR_TYPE_OF(Pong, pong)
HRR_TYPE_OF(Bye, bye)
HRR_TYPE_OF(ViewRequest, view_request)
HRR_TYPE_OF(CodecSettings, codec_settings)
HRR_TYPE_OF(Lights, lights)
HRR_TYPE_OF(Animation, animation)
HRR_TYPE_OF(Variant, variant)
HRR_TYPE_OF(BoundsRequest, bounds_request)
HRR_TYPE_OF(Parameter, parameter)
HRR_TYPE_OF(Pointer, pointer)
HRR_TYPE_OF(ParameterInfo, parameter_info)
HRR_TYPE_OF(Bounds, bounds)
HRR_TYPE_OF(FrameBegin, frame_begin)
HRR_TYPE_OF(Tile, tile)
HRR_TYPE_OF(FrameEnd, frame_end)
HRR_TYPE_OF(AnimationInfo, animation_info)
HRR_TYPE_OF(VariantInfo, variant_info)
#undef HRR_TYPE_OF
}  // namespace

MessageType type_of(const Message& message) {
    return std::visit([](const auto& m) { return TypeOf<std::decay_t<decltype(m)>>::value; }, message);
}

Light point_light_at(const std::array<double, 3>& position) {
    Light l;
    l.enabled = true;
    l.position = {float(position[0]), float(position[1]), float(position[2]), 1.0f};
    l.ambient = {0.1f, 0.1f, 0.1f, 1};
    l.diffuse = {0.9f, 0.9f, 0.9f, 1};
    l.specular = {0.3f, 0.3f, 0.3f, 1};
    return l;
}

std::optional<Role> sender_role(MessageType type) {
    const auto t = static_cast<std::uint8_t>(type);
    if (t >= 0x10 && t < 0x20) return Role::client;
    if (t >= 0x20 && t < 0x30) return Role::server;
    return std::nullopt;
}

}  // namespace hrr::protocol
