#include "protocol/message_codec.hpp"

#include <string>

#include "protocol/message_validation.hpp"
#include "protocol/wire_format.hpp"

namespace hrr::protocol {
namespace {

// ---- encoding -------------------------------------------------------------

void put(WireWriter& w, const Mat4& m) {
    for (double v : m) w.f64(v);
}
template <std::size_t N>
void put(WireWriter& w, const std::array<float, N>& values) {
    for (float v : values) w.f32(v);
}
template <class E>
void put_enum(WireWriter& w, E e) {
    w.u8(static_cast<std::uint8_t>(e));
}

void put(WireWriter& w, const ViewSpec& s) {
    w.u16(s.view_id);
    put_enum(w, s.eye);
    put_enum(w, s.depth_convention);
    put_enum(w, s.depth_range);
    w.u8(0);
    w.u8(0);
    w.u8(0);
    w.u16(s.width);
    w.u16(s.height);
    put(w, s.model);
    put(w, s.view);
    put(w, s.projection);
    put(w, s.head);
}

void put(WireWriter& w, const Hello& m) {
    put_enum(w, m.role);
    w.u8(0);
    w.u16(m.min_version);
    w.u16(m.max_version);
    w.u32(m.codec_caps);
    w.u32(m.max_payload);
    w.string(m.software);
}
void put(WireWriter& w, const Error& m) {
    w.u16(static_cast<std::uint16_t>(m.code));
    w.string(m.text);
}
void put(WireWriter& w, const Ping& m) {
    w.u64(m.nonce);
    w.u64(m.sender_time_ns);
}
void put(WireWriter& w, const Pong& m) {
    w.u64(m.nonce);
    w.u64(m.sender_time_ns);
    w.u64(m.replier_time_ns);
}
void put(WireWriter& w, const Bye& m) { w.u16(m.reason); }
void put(WireWriter& w, const ViewRequest& m) {
    w.u64(m.request_id);
    w.u64(m.client_time_ns);
    w.i32(m.timestep);
    w.u16(static_cast<std::uint16_t>(m.views.size()));
    for (const auto& v : m.views) put(w, v);
}
void put(WireWriter& w, const CodecSettings& m) {
    put_enum(w, m.color_codec);
    put_enum(w, m.color_entropy);
    w.u8(m.jpeg_quality);
    put_enum(w, m.jpeg_subsampling);
    put_enum(w, m.depth_codec);
    put_enum(w, m.depth_entropy);
    w.u8(m.tile_flags_allowed);
    w.u8(0);
    w.f64(m.zfp_parameter);
    w.u16(m.tile_size);
}
void put(WireWriter& w, const Lights& m) {
    w.u8(static_cast<std::uint8_t>(m.lights.size()));
    for (const Light& l : m.lights) {
        w.u8(l.enabled ? 1 : 0);
        put(w, l.position);
        put(w, l.ambient);
        put(w, l.diffuse);
        put(w, l.specular);
        put(w, l.spot_direction);
        w.f32(l.spot_exponent);
        w.f32(l.spot_cutoff);
        put(w, l.attenuation);
    }
}
void put(WireWriter& w, const Animation& m) { w.i32(m.timestep); }
void put(WireWriter& w, const Variant& m) {
    w.string(m.name);
    w.u8(m.visible ? 1 : 0);
}
void put(WireWriter&, const BoundsRequest&) {}
void put(WireWriter& w, const Parameter& m) {
    w.u16(m.parameter_id);
    w.u16(0);
    for (double v : m.value) w.f64(v);
}
void put(WireWriter& w, const Pointer& m) {
    w.u8(m.pointer_id);
    w.u8(0);
    w.u16(0);
    w.u32(m.buttons);
    for (double a : m.axes) w.f64(a);
    put(w, m.pointer_to_scene);
}
void put(WireWriter& w, const ParameterInfo& m) {
    w.u16(m.parameter_id);
    w.u16(m.parameter_count);
    put_enum(w, m.kind);
    w.u8(0);
    w.f64(m.min);
    w.f64(m.max);
    for (double v : m.value) w.f64(v);
    w.string(m.name);
    w.string(m.label);
    w.string(m.choices);
}
void put(WireWriter& w, const Bounds& m) {
    for (double c : m.center) w.f64(c);
    w.f64(m.radius);
    w.u32(m.modification_count);
}
void put(WireWriter& w, const FrameBegin& m) {
    w.u64(m.frame_id);
    w.u64(m.request_id);
    w.u64(m.client_time_ns);
    w.i32(m.timestep);
    w.u32(m.modification_count);
    w.u16(static_cast<std::uint16_t>(m.views.size()));
    for (const FrameView& v : m.views) {
        put(w, v.spec);
        put(w, v.background);
        w.u16(v.tiles_x);
        w.u16(v.tiles_y);
    }
}
// TILE up to its data: the part a transport may carry apart from the pixels.
void put_fixed(WireWriter& w, const Tile& m) {
    w.u64(m.frame_id);
    w.u16(m.view_id);
    put_enum(w, m.layer);
    put_enum(w, m.codec);
    put_enum(w, m.entropy);
    w.u8(m.tile_flags);
    put_enum(w, m.jpeg_subsampling);
    w.u8(0);
    w.u16(m.x);
    w.u16(m.y);
    w.u16(m.w);
    w.u16(m.h);
    w.u32(m.raw_size);
    w.u32(static_cast<std::uint32_t>(m.data.size()));
}
void put(WireWriter& w, const Tile& m) {
    put_fixed(w, m);
    w.bytes(m.data);
}
void put(WireWriter& w, const FrameEnd& m) {
    w.u64(m.frame_id);
    w.u32(m.tile_count);
    w.f32(m.render_ms);
    w.f32(m.composite_ms);
    w.f32(m.encode_ms);
}
void put(WireWriter& w, const AnimationInfo& m) {
    w.u32(m.timestep_count);
    w.i32(m.current);
}
void put(WireWriter& w, const VariantInfo& m) {
    w.string(m.name);
    w.u8(m.visible ? 1 : 0);
}

// ---- decoding -------------------------------------------------------------

// Reads fields; remembers the first enum value out of range, so that a short
// payload (5) is told apart from a bad value (6) after the whole parse.
class PayloadParser {
public:
    explicit PayloadParser(std::span<const std::uint8_t> payload) : r(payload) {}

    template <class E>
    E enumeration(std::uint8_t first, std::uint8_t last, const char* what) {
        const std::uint8_t raw = r.u8();
        if (r.ok() && (raw < first || raw > last)) flag(std::string(what) + " value " + std::to_string(raw) + " is unknown");
        return static_cast<E>(raw);
    }
    bool boolean(const char* what) { return enumeration<std::uint8_t>(0, 1, what) == 1; }
    void flag(std::string text) {
        if (!bad_value) bad_value = ProtocolError{ErrorCode::value_out_of_range, std::move(text)};
    }
    void get(Mat4& m) {
        for (double& v : m) v = r.f64();
    }
    template <std::size_t N>
    void get(std::array<float, N>& values) {
        for (float& v : values) v = r.f32();
    }
    void get(ViewSpec& s) {
        s.view_id = r.u16();
        s.eye = enumeration<Eye>(0, 2, "ViewSpec eye");
        s.depth_convention = enumeration<DepthConvention>(0, 1, "ViewSpec depth_convention");
        s.depth_range = enumeration<DepthRange>(0, 1, "ViewSpec depth_range");
        r.bytes(3);  // reserved: written as 0, ignored so that v1 readers accept future use
        s.width = r.u16();
        s.height = r.u16();
        get(s.model);
        get(s.view);
        get(s.projection);
        get(s.head);
    }
    // A count beyond its limit is refused before any element is read or allocated.
    bool count_within(std::size_t count, std::size_t first, std::size_t last, const char* what) {
        if (r.ok() && (count < first || count > last)) {
            flag(std::string(what) + " " + std::to_string(count) + " is outside " + std::to_string(first) + ".." +
                 std::to_string(last));
            return false;
        }
        return r.ok();
    }

    Result<Message> finish(Message message) {
        if (!r.ok()) return ProtocolError{ErrorCode::malformed_payload, std::string(to_string(type_of(message))) + " payload is too short"};
        if (bad_value) return *bad_value;
        if (r.remaining() != 0)
            return ProtocolError{ErrorCode::malformed_payload, std::string(to_string(type_of(message))) + " payload has " +
                                                                   std::to_string(r.remaining()) + " trailing bytes"};
        if (auto e = validate(message)) return *e;
        return message;
    }

    WireReader r;
    std::optional<ProtocolError> bad_value;
};

Result<Message> parse(PayloadParser& p, Hello m) {
    m.role = p.enumeration<Role>(1, 2, "HELLO role");
    p.r.u8();  // reserved
    m.min_version = p.r.u16();
    m.max_version = p.r.u16();
    m.codec_caps = p.r.u32();
    m.max_payload = p.r.u32();
    m.software = p.r.string();
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, Error m) {
    m.code = static_cast<ErrorCode>(p.r.u16());
    m.text = p.r.string();
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, Ping m) {
    m.nonce = p.r.u64();
    m.sender_time_ns = p.r.u64();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, Pong m) {
    m.nonce = p.r.u64();
    m.sender_time_ns = p.r.u64();
    m.replier_time_ns = p.r.u64();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, Bye m) {
    m.reason = p.r.u16();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, ViewRequest m) {
    m.request_id = p.r.u64();
    m.client_time_ns = p.r.u64();
    m.timestep = p.r.i32();
    const std::uint16_t count = p.r.u16();
    if (p.count_within(count, 1, max_views, "VIEW_REQUEST view_count")) {
        m.views.resize(count);
        for (auto& v : m.views) p.get(v);
    }
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, CodecSettings m) {
    m.color_codec = p.enumeration<Codec>(0, codec_count - 1, "CODEC_SETTINGS color_codec");
    m.color_entropy = p.enumeration<Entropy>(0, 2, "CODEC_SETTINGS color_entropy");
    m.jpeg_quality = p.r.u8();
    m.jpeg_subsampling = p.enumeration<JpegSubsampling>(0, 2, "CODEC_SETTINGS jpeg_subsampling");
    m.depth_codec = p.enumeration<Codec>(0, codec_count - 1, "CODEC_SETTINGS depth_codec");
    m.depth_entropy = p.enumeration<Entropy>(0, 2, "CODEC_SETTINGS depth_entropy");
    m.tile_flags_allowed = p.r.u8();
    p.r.u8();  // reserved
    m.zfp_parameter = p.r.f64();
    m.tile_size = p.r.u16();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, Lights m) {
    const std::uint8_t count = p.r.u8();
    if (p.count_within(count, 0, max_lights, "LIGHTS count")) {
        m.lights.resize(count);
        for (Light& l : m.lights) {
            l.enabled = p.boolean("LIGHTS enabled");
            p.get(l.position);
            p.get(l.ambient);
            p.get(l.diffuse);
            p.get(l.specular);
            p.get(l.spot_direction);
            l.spot_exponent = p.r.f32();
            l.spot_cutoff = p.r.f32();
            p.get(l.attenuation);
        }
    }
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, Animation m) {
    m.timestep = p.r.i32();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, Variant m) {
    m.name = p.r.string();
    m.visible = p.boolean("VARIANT visible");
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, BoundsRequest m) { return p.finish(m); }
Result<Message> parse(PayloadParser& p, Parameter m) {
    m.parameter_id = p.r.u16();
    p.r.u16();  // reserved
    for (double& v : m.value) v = p.r.f64();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, Pointer m) {
    m.pointer_id = p.r.u8();
    p.r.u8();  // reserved
    p.r.u16();
    m.buttons = p.r.u32();
    for (double& a : m.axes) a = p.r.f64();
    p.get(m.pointer_to_scene);
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, ParameterInfo m) {
    m.parameter_id = p.r.u16();
    m.parameter_count = p.r.u16();
    m.kind = p.enumeration<ParameterKind>(0, 4, "PARAMETER_INFO kind");
    p.r.u8();  // reserved
    m.min = p.r.f64();
    m.max = p.r.f64();
    for (double& v : m.value) v = p.r.f64();
    m.name = p.r.string();
    m.label = p.r.string();
    m.choices = p.r.string();
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, Bounds m) {
    for (double& c : m.center) c = p.r.f64();
    m.radius = p.r.f64();
    m.modification_count = p.r.u32();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, FrameBegin m) {
    m.frame_id = p.r.u64();
    m.request_id = p.r.u64();
    m.client_time_ns = p.r.u64();
    m.timestep = p.r.i32();
    m.modification_count = p.r.u32();
    const std::uint16_t count = p.r.u16();
    if (p.count_within(count, 1, max_views, "FRAME_BEGIN view_count")) {
        m.views.resize(count);
        for (FrameView& v : m.views) {
            p.get(v.spec);
            p.get(v.background);
            v.tiles_x = p.r.u16();
            v.tiles_y = p.r.u16();
        }
    }
    return p.finish(std::move(m));
}
// Returns the data size the fixed part announces.
std::uint32_t parse_fixed(PayloadParser& p, Tile& m) {
    m.frame_id = p.r.u64();
    m.view_id = p.r.u16();
    m.layer = p.enumeration<Layer>(0, 1, "TILE layer");
    m.codec = p.enumeration<Codec>(0, codec_count - 1, "TILE codec");
    m.entropy = p.enumeration<Entropy>(0, 2, "TILE entropy");
    m.tile_flags = p.r.u8();
    m.jpeg_subsampling = p.enumeration<JpegSubsampling>(0, 2, "TILE jpeg_subsampling");
    p.r.u8();  // reserved
    m.x = p.r.u16();
    m.y = p.r.u16();
    m.w = p.r.u16();
    m.h = p.r.u16();
    m.raw_size = p.r.u32();
    return p.r.u32();
}
Result<Message> parse(PayloadParser& p, Tile m) {
    const std::uint32_t data_size = parse_fixed(p, m);
    if (p.r.ok() && data_size != p.r.remaining())
        return ProtocolError{ErrorCode::malformed_payload, "TILE data_size " + std::to_string(data_size) + " but " +
                                                               std::to_string(p.r.remaining()) + " bytes follow"};
    const auto data = p.r.bytes(data_size);
    m.data.assign(data.begin(), data.end());
    return p.finish(std::move(m));
}
Result<Message> parse(PayloadParser& p, FrameEnd m) {
    m.frame_id = p.r.u64();
    m.tile_count = p.r.u32();
    m.render_ms = p.r.f32();
    m.composite_ms = p.r.f32();
    m.encode_ms = p.r.f32();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, AnimationInfo m) {
    m.timestep_count = p.r.u32();
    m.current = p.r.i32();
    return p.finish(m);
}
Result<Message> parse(PayloadParser& p, VariantInfo m) {
    m.name = p.r.string();
    m.visible = p.boolean("VARIANT_INFO visible");
    return p.finish(std::move(m));
}

}  // namespace

void write_header(const Header& header, std::span<std::uint8_t, header_size> out) {
    std::vector<std::uint8_t> bytes;
    bytes.reserve(header_size);
    WireWriter w(bytes);
    for (std::uint8_t b : magic) w.u8(b);
    w.u8(protocol_version);
    w.u8(header.type);
    w.u16(header.flags);
    w.u32(header.payload_size);
    w.u32(header.sequence);
    std::copy(bytes.begin(), bytes.end(), out.begin());
}

Result<Header> parse_header(std::span<const std::uint8_t, header_size> in) {
    WireReader r(in);
    for (std::uint8_t expected : magic)
        if (r.u8() != expected) return ProtocolError{ErrorCode::bad_magic, "message does not start with HRR1"};
    const std::uint8_t version = r.u8();
    if (version != protocol_version)
        return ProtocolError{ErrorCode::unsupported_version, "message version " + std::to_string(version) + ", this side speaks 1"};
    Header h;
    h.type = r.u8();
    h.flags = r.u16();
    h.payload_size = r.u32();
    h.sequence = r.u32();
    if (h.flags != 0) return ProtocolError{ErrorCode::value_out_of_range, "header flags must be 0 in version 1"};
    return h;
}

namespace {
template <class M>
std::optional<ProtocolError> validated_payload(const M& message, std::vector<std::uint8_t>& out) {
    if (auto e = validate(message)) return e;
    WireWriter w(out);
    put(w, message);
    return std::nullopt;
}
}  // namespace

std::optional<ProtocolError> encode_payload(const Message& message, std::vector<std::uint8_t>& out) {
    if (auto e = validate(message)) return e;
    WireWriter w(out);
    std::visit([&](const auto& m) { put(w, m); }, message);
    return std::nullopt;
}
std::optional<ProtocolError> encode_payload(const FrameBegin& message, std::vector<std::uint8_t>& out) { return validated_payload(message, out); }

std::optional<ProtocolError> encode_tile_fixed(const Tile& tile, std::vector<std::uint8_t>& out) {
    if (auto e = validate(tile)) return e;
    WireWriter w(out);
    put_fixed(w, tile);
    return std::nullopt;
}

Result<TileFixedPart> decode_tile_fixed(std::span<const std::uint8_t> bytes) {
    if (bytes.size() != tile_fixed_size)
        return ProtocolError{ErrorCode::malformed_payload, "TILE fixed part of " + std::to_string(bytes.size()) + " bytes, not 32"};
    PayloadParser p(bytes);
    TileFixedPart part;
    part.data_size = parse_fixed(p, part.tile);
    if (p.bad_value) return *p.bad_value;
    return part;
}

Result<Tile> with_data(TileFixedPart&& part, TileBytes&& data) {
    if (data.size() != part.data_size)
        return ProtocolError{ErrorCode::malformed_payload, "TILE data_size " + std::to_string(part.data_size) + " but " +
                                                               std::to_string(data.size()) + " bytes came"};
    part.tile.data = std::move(data);
    if (auto e = validate(part.tile)) return *e;
    return std::move(part.tile);
}

std::optional<ProtocolError> encode_message(const Message& message, std::uint32_t sequence, std::vector<std::uint8_t>& out) {
    const std::size_t start = out.size();
    out.resize(start + header_size);
    if (auto e = encode_payload(message, out)) {
        out.resize(start);
        return e;
    }
    const std::size_t payload = out.size() - start - header_size;
    if (payload > UINT32_MAX) {
        out.resize(start);
        return ProtocolError{ErrorCode::payload_too_large, "payload does not fit u32"};
    }
    Header h{static_cast<std::uint8_t>(type_of(message)), 0, static_cast<std::uint32_t>(payload), sequence};
    write_header(h, std::span<std::uint8_t, header_size>(out.data() + start, header_size));
    return std::nullopt;
}

Result<Message> decode_payload(MessageType type, std::span<const std::uint8_t> payload) {
    PayloadParser p(payload);
    switch (type) {
        case MessageType::hello: return parse(p, Hello{});
        case MessageType::error: return parse(p, Error{});
        case MessageType::ping: return parse(p, Ping{});
        case MessageType::pong: return parse(p, Pong{});
        case MessageType::bye: return parse(p, Bye{});
        case MessageType::view_request: return parse(p, ViewRequest{});
        case MessageType::codec_settings: return parse(p, CodecSettings{});
        case MessageType::lights: return parse(p, Lights{});
        case MessageType::animation: return parse(p, Animation{});
        case MessageType::variant: return parse(p, Variant{});
        case MessageType::bounds_request: return parse(p, BoundsRequest{});
        case MessageType::parameter: return parse(p, Parameter{});
        case MessageType::pointer: return parse(p, Pointer{});
        case MessageType::parameter_info: return parse(p, ParameterInfo{});
        case MessageType::bounds: return parse(p, Bounds{});
        case MessageType::frame_begin: return parse(p, FrameBegin{});
        case MessageType::tile: return parse(p, Tile{});
        case MessageType::frame_end: return parse(p, FrameEnd{});
        case MessageType::animation_info: return parse(p, AnimationInfo{});
        case MessageType::variant_info: return parse(p, VariantInfo{});
    }
    return ProtocolError{ErrorCode::unexpected_message, "unknown message type"};
}

}  // namespace hrr::protocol
