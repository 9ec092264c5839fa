#include "protocol/message_validation.hpp"

#include <cmath>
#include <set>
#include <string>

#include "protocol/parameter_rules.hpp"

namespace hrr::protocol {
namespace {

ProtocolError out_of_range(std::string text) { return {ErrorCode::value_out_of_range, std::move(text)}; }

std::optional<ProtocolError> check_string(std::string_view field, const std::string& s) {
    if (s.size() > max_string_bytes)
        return out_of_range(std::string(field) + " is " + std::to_string(s.size()) + " bytes, over 1024");
    if (!is_valid_utf8(s)) return out_of_range(std::string(field) + " is not valid UTF-8");
    return std::nullopt;
}

template <std::size_t N>
bool finite(const std::array<float, N>& values) {
    for (float v : values)
        if (!std::isfinite(v)) return false;
    return true;
}

bool is_version_compatible(const Hello& h) { return h.min_version >= 1 && h.min_version <= h.max_version; }

std::optional<ProtocolError> check(const Hello& m) {
    if (m.role != Role::server && m.role != Role::client) return out_of_range("HELLO role is neither 1 nor 2");
    if (!is_version_compatible(m)) return out_of_range("HELLO version range is empty or starts at 0");
    if (m.max_payload < min_max_payload)
        return out_of_range("HELLO max_payload " + std::to_string(m.max_payload) + " is under 65536");
    return check_string("HELLO software", m.software);
}

std::optional<ProtocolError> check(const Error& m) {
    const auto code = static_cast<std::uint16_t>(m.code);
    if (code < first_error_code || code > last_error_code)
        return out_of_range("ERROR code " + std::to_string(code) + " is unknown");
    return check_string("ERROR text", m.text);
}

std::optional<ProtocolError> check(const Ping&) { return std::nullopt; }
std::optional<ProtocolError> check(const Pong&) { return std::nullopt; }
std::optional<ProtocolError> check(const Bye&) { return std::nullopt; }
std::optional<ProtocolError> check(const BoundsRequest&) { return std::nullopt; }

std::optional<ProtocolError> check_timestep(const char* what, std::int32_t timestep) {
    if (timestep < -1) return out_of_range(std::string(what) + " timestep " + std::to_string(timestep) + " is below -1");
    return std::nullopt;
}

template <class Views, class SpecOf>
std::optional<ProtocolError> check_views(const char* what, const Views& views, SpecOf spec_of) {
    if (views.empty() || views.size() > max_views)
        return out_of_range(std::string(what) + " view_count " + std::to_string(views.size()) + " is outside 1..64");
    std::set<std::uint16_t> ids;
    for (const auto& v : views) {
        if (auto e = validate(spec_of(v))) return e;
        if (!ids.insert(spec_of(v).view_id).second)
            return out_of_range(std::string(what) + " names view " + std::to_string(spec_of(v).view_id) + " twice");
    }
    return std::nullopt;
}

std::optional<ProtocolError> check(const ViewRequest& m) {
    if (auto e = check_timestep("VIEW_REQUEST", m.timestep)) return e;
    return check_views("VIEW_REQUEST", m.views, [](const ViewSpec& s) -> const ViewSpec& { return s; });
}

bool is_entropy(Entropy e) { return e == Entropy::none || e == Entropy::lz4 || e == Entropy::zstd; }
bool is_subsampling(JpegSubsampling s) {
    return s == JpegSubsampling::s444 || s == JpegSubsampling::s422 || s == JpegSubsampling::s420;
}

std::optional<ProtocolError> check(const CodecSettings& m) {
    if (!codec_fits_layer(m.color_codec, Layer::color)) return out_of_range("CODEC_SETTINGS color_codec is not a colour codec");
    if (!codec_fits_layer(m.depth_codec, Layer::depth)) return out_of_range("CODEC_SETTINGS depth_codec is not a depth codec");
    if (!is_entropy(m.color_entropy) || !is_entropy(m.depth_entropy)) return out_of_range("CODEC_SETTINGS entropy is unknown");
    if (m.jpeg_quality < 1 || m.jpeg_quality > 100) return out_of_range("CODEC_SETTINGS jpeg_quality is outside 1..100");
    if (!is_subsampling(m.jpeg_subsampling)) return out_of_range("CODEC_SETTINGS jpeg_subsampling is unknown");
    if ((m.tile_flags_allowed & ~tile_flag::all) != 0) return out_of_range("CODEC_SETTINGS tile_flags_allowed has unknown bits");
    if (!std::isfinite(m.zfp_parameter)) return out_of_range("CODEC_SETTINGS zfp_parameter is not finite");
    if (m.tile_size < 64 || m.tile_size > 1024 || m.tile_size % 16 != 0)
        return out_of_range("CODEC_SETTINGS tile_size " + std::to_string(m.tile_size) + " is not a multiple of 16 in 64..1024");
    return std::nullopt;
}

std::optional<ProtocolError> check(const Lights& m) {
    if (m.lights.size() > max_lights) return out_of_range("LIGHTS count is over 8");
    for (const Light& l : m.lights) {
        if (!finite(l.position) || !finite(l.ambient) || !finite(l.diffuse) || !finite(l.specular) ||
            !finite(l.spot_direction) || !finite(l.attenuation) || !std::isfinite(l.spot_exponent) ||
            !std::isfinite(l.spot_cutoff))
            return out_of_range("LIGHTS has a non-finite value");
        // OpenGL's fixed-function ranges, which the server's shading follows.
        if (l.spot_exponent < 0.0f || l.spot_exponent > 128.0f) return out_of_range("LIGHTS spot_exponent is outside 0..128");
        if (!((l.spot_cutoff >= 0.0f && l.spot_cutoff <= 90.0f) || l.spot_cutoff == 180.0f))
            return out_of_range("LIGHTS spot_cutoff is neither in 0..90 nor 180");
        for (float a : l.attenuation)
            if (a < 0.0f) return out_of_range("LIGHTS attenuation is negative");
    }
    return std::nullopt;
}

std::optional<ProtocolError> check(const Animation& m) { return check_timestep("ANIMATION", m.timestep); }

std::optional<ProtocolError> check_name(const char* what, const std::string& name) {
    if (name.empty()) return out_of_range(std::string(what) + " name is empty");
    return check_string(std::string(what) + " name", name);
}

std::optional<ProtocolError> check(const Variant& m) { return check_name("VARIANT", m.name); }
std::optional<ProtocolError> check(const VariantInfo& m) { return check_name("VARIANT_INFO", m.name); }

std::optional<ProtocolError> check(const Parameter& m) {
    for (double v : m.value)
        if (!std::isfinite(v)) return out_of_range("PARAMETER value is not finite");
    return std::nullopt;
}

std::optional<ProtocolError> check(const Pointer& m) {
    for (double a : m.axes)
        if (!(a >= -1.0 && a <= 1.0)) return out_of_range("POINTER axis is outside [-1, 1]");
    if (!math::all_finite(m.pointer_to_scene)) return out_of_range("POINTER pointer_to_scene has a non-finite entry");
    return std::nullopt;
}

std::optional<ProtocolError> check(const ParameterInfo& m) {
    if (auto problem = parameter_info_problem(m)) return out_of_range("PARAMETER_INFO " + *problem);
    return std::nullopt;
}

std::optional<ProtocolError> check(const Bounds& m) {
    for (double c : m.center)
        if (!std::isfinite(c)) return out_of_range("BOUNDS center is not finite");
    if (!std::isfinite(m.radius) || m.radius < 0.0) return out_of_range("BOUNDS radius is negative or not finite");
    return std::nullopt;
}

std::optional<ProtocolError> check(const FrameBegin& m) {
    if (auto e = check_timestep("FRAME_BEGIN", m.timestep)) return e;
    if (auto e = check_views("FRAME_BEGIN", m.views, [](const FrameView& v) -> const ViewSpec& { return v.spec; })) return e;
    for (const FrameView& v : m.views) {
        for (float c : v.background)
            if (!(c >= 0.0f && c <= 1.0f)) return out_of_range("FRAME_BEGIN background is outside [0, 1]");
        if (v.tiles_x < 1 || v.tiles_x > v.spec.width || v.tiles_y < 1 || v.tiles_y > v.spec.height)
            return out_of_range("FRAME_BEGIN tiles_x/tiles_y is zero or exceeds the view's pixels");
    }
    return std::nullopt;
}

std::optional<ProtocolError> check(const Tile& m) {
    if (m.layer != Layer::color && m.layer != Layer::depth) return out_of_range("TILE layer is unknown");
    if (static_cast<std::uint8_t>(m.codec) >= codec_count) return out_of_range("TILE codec is unknown");
    if (!codec_fits_layer(m.codec, m.layer)) return out_of_range("TILE codec does not fit its layer");
    if (!is_entropy(m.entropy)) return out_of_range("TILE entropy is unknown");
    if (!is_subsampling(m.jpeg_subsampling)) return out_of_range("TILE jpeg_subsampling is unknown");
    if ((m.tile_flags & ~tile_flag::all) != 0) return out_of_range("TILE tile_flags has unknown bits");
    if (m.tile_flags == tile_flag::all) return out_of_range("TILE is flagged both BACKGROUND and UNCHANGED");
    if (m.w == 0 || m.h == 0) return out_of_range("TILE has a zero size");
    if (std::uint32_t{m.x} + m.w > max_view_extent || std::uint32_t{m.y} + m.h > max_view_extent)
        return out_of_range("TILE reaches past the largest view");
    if (m.tile_flags != 0) {
        if (m.raw_size != 0 || !m.data.empty()) return out_of_range("flagged TILE carries data");
        return std::nullopt;
    }
    if (m.raw_size == 0) return out_of_range("TILE raw_size is zero");
    const std::uint64_t limit = raw_size_limit(m.codec, m.w, m.h);
    if (codec_has_fixed_raw_size(m.codec) ? m.raw_size != limit : m.raw_size > limit)
        return out_of_range("TILE raw_size " + std::to_string(m.raw_size) + " does not fit " + to_string(m.codec) + " " +
                            std::to_string(m.w) + "x" + std::to_string(m.h));
    if (m.entropy == Entropy::none && m.data.size() != m.raw_size)
        return out_of_range("TILE without entropy stage has data_size != raw_size");
    if (m.data.empty()) return out_of_range("TILE data is empty");
    return std::nullopt;
}

std::optional<ProtocolError> check(const FrameEnd& m) {
    for (float t : {m.render_ms, m.composite_ms, m.encode_ms})
        if (!(std::isfinite(t) && t >= 0.0f)) return out_of_range("FRAME_END stage time is negative or not finite");
    return std::nullopt;
}

std::optional<ProtocolError> check(const AnimationInfo& m) {
    if (m.current < -1) return out_of_range("ANIMATION_INFO current is below -1");
    if (m.current >= 0 && static_cast<std::uint32_t>(m.current) >= m.timestep_count)
        return out_of_range("ANIMATION_INFO current is not below timestep_count");
    return std::nullopt;
}

}  // namespace

std::optional<ProtocolError> validate(const ViewSpec& s) {
    if (static_cast<std::uint8_t>(s.eye) > 2) return out_of_range("ViewSpec eye is unknown");
    if (static_cast<std::uint8_t>(s.depth_convention) > 1) return out_of_range("ViewSpec depth_convention is unknown");
    if (static_cast<std::uint8_t>(s.depth_range) > 1) return out_of_range("ViewSpec depth_range is unknown");
    if (s.width < 1 || s.width > max_view_extent || s.height < 1 || s.height > max_view_extent)
        return out_of_range("ViewSpec size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                            " is outside 1..16384");
    if (!math::all_finite(s.model) || !math::all_finite(s.view) || !math::all_finite(s.projection) ||
        !math::all_finite(s.head))
        return out_of_range("ViewSpec of view " + std::to_string(s.view_id) + " has a non-finite matrix entry");
    // det(P·V·M) = det P · det V · det M: judging each factor on its own scale
    // stays exact where the product would mix units of wildly different size.
    if (math::is_singular(s.projection) || math::is_singular(s.view) || math::is_singular(s.model))
        return out_of_range("ViewSpec of view " + std::to_string(s.view_id) + " has a singular projection*view*model");
    return std::nullopt;
}

std::optional<ProtocolError> validate(const Message& message) {
    return std::visit([](const auto& m) { return check(m); }, message);
}
std::optional<ProtocolError> validate(const FrameBegin& message) { return check(message); }
std::optional<ProtocolError> validate(const Tile& message) { return check(message); }

bool codec_has_fixed_raw_size(Codec codec) { return codec != Codec::jpeg && codec != Codec::zfp; }

std::uint64_t raw_size_limit(Codec codec, std::uint16_t w, std::uint16_t h) {
    const std::uint64_t pixels = std::uint64_t{w} * h;
    const std::uint64_t blocks = std::uint64_t{(w + 3u) / 4u} * ((h + 3u) / 4u);
    switch (codec) {
        case Codec::rgba8:
        case Codec::f32: return pixels * 4;
        case Codec::u24: return pixels * 3;
        case Codec::quant24:
        case Codec::quant16: return blocks * 12;
        // A JPEG or zfp stream larger than this is not a compressed tile but an attack on memory.
        case Codec::jpeg:
        case Codec::zfp: return pixels * 8 + 4096;
    }
    return 0;
}

bool is_valid_utf8(std::string_view text) {
    std::size_t i = 0;
    while (i < text.size()) {
        const auto c = static_cast<unsigned char>(text[i]);
        std::size_t extra = 0;
        std::uint32_t cp = 0;
        if (c < 0x80) {
            ++i;
            continue;
        } else if ((c & 0xE0) == 0xC0) {
            extra = 1;
            cp = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            extra = 2;
            cp = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            extra = 3;
            cp = c & 0x07;
        } else {
            return false;
        }
        if (i + extra >= text.size()) return false;
        for (std::size_t k = 1; k <= extra; ++k) {
            const auto cc = static_cast<unsigned char>(text[i + k]);
            if ((cc & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (cc & 0x3F);
        }
        static constexpr std::uint32_t smallest[] = {0, 0x80, 0x800, 0x10000};
        if (cp < smallest[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
        i += extra + 1;
    }
    return true;
}

}  // namespace hrr::protocol
