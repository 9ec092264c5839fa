#include "common/config/config_loader.hpp"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cctype>
#include <set>
#include <sstream>

#include "common/config/json_depth.hpp"
#include "common/math/vec3.hpp"

namespace hrr::config {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// One spelling per enum value: reading and writing use the same tables.
template <class E>
using Names = std::vector<std::pair<const char*, E>>;

const Names<LinkRole> role_names{{"connect", LinkRole::connect}, {"listen", LinkRole::listen}};
const Names<ColorCodec> color_names{{"rgba8", ColorCodec::rgba8}, {"jpeg", ColorCodec::jpeg}};
const Names<DepthCodec> depth_names{{"f32", DepthCodec::f32},         {"u24", DepthCodec::u24}, {"quant24", DepthCodec::quant24},
                                    {"quant16", DepthCodec::quant16}, {"zfp", DepthCodec::zfp}};
const Names<EntropyStage> entropy_names{{"none", EntropyStage::none}, {"lz4", EntropyStage::lz4}, {"zstd", EntropyStage::zstd}};
const Names<JpegSubsampling> subsampling_names{{"444", JpegSubsampling::s444}, {"422", JpegSubsampling::s422}, {"420", JpegSubsampling::s420}};
const Names<Layout> layout_names{{"screens", Layout::screens},
                                 {"cubemap6", Layout::cubemap6},
                                 {"cubemap5", Layout::cubemap5},
                                 {"cubemap1+4/4", Layout::cubemap1_4_4},
                                 {"single", Layout::single}};
const Names<DepthConvention> convention_names{{"standard", DepthConvention::standard}, {"reversed", DepthConvention::reversed}};
const Names<DepthRange> range_names{{"zero_to_one", DepthRange::zero_to_one}, {"minus_one_to_one", DepthRange::minus_one_to_one}};
const Names<TrackingSource> source_names{{"static", TrackingSource::fixed},
                                         {"scripted", TrackingSource::scripted},
                                         {"dtrack", TrackingSource::dtrack},
                                         {"json", TrackingSource::json}};
const Names<ScriptPath> script_names{{"orbit", ScriptPath::orbit}, {"sway", ScriptPath::sway}};
const Names<StereoMode> stereo_names{{"side-by-side", StereoMode::side_by_side}, {"quad-buffer", StereoMode::quad_buffer}};
const Names<Reprojection> reprojection_names{{"asis", Reprojection::asis},
                                             {"points", Reprojection::points},
                                             {"adaptive", Reprojection::adaptive},
                                             {"mesh", Reprojection::mesh},
                                             {"mesh-holes", Reprojection::mesh_holes}};
const Names<Backend> backend_names{{"offscreen", Backend::offscreen}, {"gl", Backend::gl}};
const Names<TileHandling> tiles_names{{"forward", TileHandling::forward}, {"decode", TileHandling::decode}};
const Names<NavigationMode> navigation_names{{"fly", NavigationMode::fly}, {"walk", NavigationMode::walk}, {"none", NavigationMode::none}};
const Names<Eye> eye_names{{"mono", Eye::mono}, {"left", Eye::left}, {"right", Eye::right}, {"stereo", Eye::stereo}};

template <class E>
const char* name_of(const Names<E>& names, E value) {
    for (const auto& [name, v] : names)
        if (v == value) return name;
    return "?";
}

std::string resolve(const fs::path& base_dir, const std::string& path) {
    if (path.empty()) return path;
    const fs::path p(path);
    return (p.is_absolute() ? p : base_dir / p).lexically_normal().string();
}

// Where the files a config names are, and which of them this process looks at.
struct NamedFilesAt {
    fs::path base_dir;
    NamedFiles which;
};

enum class FileKind { mesh, other };

// A file the config names: resolved, and it must exist where this process checks it.
void existing_file(ObjectReader& r, const char* key, std::string& out, const NamedFilesAt& files, FileKind kind = FileKind::other) {
    std::string path;
    r.string(key, path, true);
    if (path.empty()) return;
    out = resolve(files.base_dir, path);
    const bool checked = files.which == NamedFiles::checked || (files.which == NamedFiles::meshes_only && kind == FileKind::mesh);
    std::error_code ec;
    if (checked && !fs::is_regular_file(out, ec)) r.error(key, "no such file: " + out);
}

// CONFIG.md §3a: a token an attacker could guess or read is no protection.
void check_token_file(ObjectReader& r, const std::string& file) {
    std::error_code ec;
    const fs::perms mode = fs::status(file, ec).permissions();  // after following links
    if (ec) return r.error("token_file", "cannot read " + file + ": " + ec.message());
    if ((mode & (fs::perms::group_read | fs::perms::others_read)) != fs::perms::none)
        return r.error("token_file", file + " is readable by group or others (chmod 600 it)");
    std::ifstream in(file, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    if (!in) return r.error("token_file", "cannot read " + file);
    std::string token = content.str();
    const auto space = [](unsigned char c) { return std::isspace(c) != 0; };
    while (!token.empty() && space(token.back())) token.pop_back();
    token.erase(token.begin(), std::find_if_not(token.begin(), token.end(), space));
    if (token.size() < 16) return r.error("token_file", "the token must be at least 16 characters (it has " + std::to_string(token.size()) + ")");
    if (!std::all_of(token.begin(), token.end(), [](unsigned char c) { return c >= 0x20 && c < 0x7f; }))
        r.error("token_file", "the token must be printable ASCII");
}

void host_port(ObjectReader& r, const char* key, HostPort& out) {
    std::string text;
    const bool given = r.has(key);
    r.string(key, text, true);
    if (!given || text.empty()) return;
    try {
        out = parse_host_port(text);
    } catch (const std::invalid_argument& e) {
        r.error(key, e.what());
    }
}

void size2(ObjectReader& r, const char* key, std::array<int, 2>& out, int low, int high) {
    const json* v = r.raw(key);
    if (!v) return;
    if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number_integer() || !(*v)[1].is_number_integer() || (*v)[0] < low ||
        (*v)[0] > high || (*v)[1] < low || (*v)[1] > high)
        return r.error(key, "expected [width, height], integers in " + std::to_string(low) + ".." + std::to_string(high));
    out = {(*v)[0].get<int>(), (*v)[1].get<int>()};
}

void unit_color(ObjectReader& r, const char* key, Vec3& out) {
    const json* v = r.raw(key);
    if (!v) return;
    Vec3 c{};
    if (!numbers(*v, 3, c.data()) || std::any_of(c.begin(), c.end(), [](double x) { return x < 0 || x > 1; }))
        return r.error(key, "expected an RGB array of 3 numbers in [0, 1]");
    out = c;
}

void regular_matrix(ObjectReader& r, const char* key, math::Mat4& out) {
    const bool given = r.has(key);
    math::Mat4 m = out;
    r.matrix(key, m);
    if (given && m != out && math::is_singular(m)) return r.error(key, "the matrix is singular");
    out = m;
}

// Rigid: a rotation (orthonormal, det +1) and a translation, last row 0 0 0 1.
bool is_rigid(const math::Mat4& m) {
    for (int c = 0; c < 3; ++c)
        if (std::abs(math::at(m, 3, c)) > 1e-9) return false;
    if (std::abs(math::at(m, 3, 3) - 1) > 1e-9) return false;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double dot = 0;
            for (int k = 0; k < 3; ++k) dot += math::at(m, k, a) * math::at(m, k, b);
            if (std::abs(dot - (a == b ? 1.0 : 0.0)) > 1e-6) return false;
        }
    return math::determinant(m) > 0;
}


// CONFIG.md §3a's two openings, each asked by the check and by the log of what `insecure` let through.
// (An address that did not parse leaves the host empty and is reported as such: parse_host_port
// refuses an empty host, which would bind every address.)
bool listens_without_mutual_tls(const RemoteConfig& r) {
    const bool mutual_tls = r.tls && !r.tls->ca_file.empty() && !r.tls->cert_file.empty() && !r.tls->key_file.empty();
    return r.role == LinkRole::listen && !r.address.host.empty() && !is_loopback_host(r.address.host) && !mutual_tls;
}
bool serves_without_token(const StatusConfig& s) { return !is_loopback_host(s.listen.host) && s.token_file.empty(); }

void read_remote(ObjectReader& r, RemoteConfig& remote, const NamedFilesAt& base) {
    r.require("role");
    r.require("address");
    r.choice("role", remote.role, role_names);
    host_port(r, "address", remote.address);
    if (const json* tls = r.raw("tls"); tls && !tls->is_null()) {
        if (!tls->is_object()) {
            r.error("tls", "expected null (plain TCP) or an object {ca_file, cert_file?, key_file?, server_name?}");
        } else {
            ObjectReader t = r.object("tls");
            TlsConfig c;
            t.require("ca_file");
            existing_file(t, "ca_file", c.ca_file, base);
            existing_file(t, "cert_file", c.cert_file, base);
            existing_file(t, "key_file", c.key_file, base);
            t.string("server_name", c.server_name);
            if (c.cert_file.empty() != c.key_file.empty()) t.error(c.cert_file.empty() ? "key_file" : "cert_file", "cert_file and key_file go together");
            // CONFIG.md §3a: the connecting side checks the name it dialled unless told another.
            if (c.server_name.empty() && remote.role == LinkRole::connect) c.server_name = remote.address.host;
            remote.tls = c;
        }
    }
    if (const json* v = r.raw("reconnect_ms")) {
        if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number_integer() || !(*v)[1].is_number_integer() || (*v)[0] < 1 ||
            (*v)[1] < (*v)[0] || (*v)[1] > 3600000)
            r.error("reconnect_ms", "expected [first, max]: integers, 1 <= first <= max <= 3600000");
        else
            remote.reconnect_ms = {(*v)[0].get<int>(), (*v)[1].get<int>()};
    }
    r.integer("heartbeat_ms", remote.heartbeat_ms, 10, 600000);
    r.integer("timeout_ms", remote.timeout_ms, 10, 3600000);
    if (const json* v = r.raw("requests_in_flight"); v && !v->is_number_integer()) {
        if (*v != "auto") r.error("requests_in_flight", "expected an integer 1..16 or \"auto\"");
        remote.requests_in_flight = RemoteConfig::requests_in_flight_auto;
    } else {
        r.integer("requests_in_flight", remote.requests_in_flight, 1, 16);
    }
    r.boolean("insecure", remote.insecure);
    // CONFIG.md §3a: whoever reaches a plain listening port and says HELLO first would become the remote.
    if (listens_without_mutual_tls(remote) && !remote.insecure)
        r.error("address", "listening on " + remote.address.host +
                               ", beyond loopback, needs remote.tls with ca_file, cert_file and key_file (the remote then proves "
                               "itself with a certificate the CA signed), or remote.insecure: true");
}

void read_codecs(ObjectReader& r, CodecConfig& c) {
    r.choice("color", c.color, color_names);
    r.choice("color_entropy", c.color_entropy, entropy_names);
    r.choice("depth_entropy", c.depth_entropy, entropy_names);
    r.integer("jpeg_quality", c.jpeg_quality, 1, 100);
    r.choice("jpeg_subsampling", c.jpeg_subsampling, subsampling_names);
    r.choice("depth", c.depth, depth_names);
    r.number("zfp_parameter", c.zfp_parameter, -64, 64);
    r.integer("tile_size", c.tile_size, 64, 1024);
    if (c.tile_size % 16 != 0) r.error("tile_size", "must be a multiple of 16");
    if (const json* v = r.raw("leave_out")) {
        std::set<std::string> seen;
        bool ok = v->is_array();
        if (ok)
            for (const auto& e : *v) ok = ok && e.is_string() && (e == "background" || e == "unchanged") && seen.insert(e.get<std::string>()).second;
        if (!ok) {
            r.error("leave_out", "expected a subset of [\"background\", \"unchanged\"]");
        } else {
            c.leave_out_background = seen.count("background") > 0;
            c.leave_out_unchanged = seen.count("unchanged") > 0;
        }
    }
    r.boolean("auto", c.automatic);
    r.number("auto_min_scale", c.auto_min_scale, 0, 1, true);
    r.number("auto_target_hz", c.auto_target_hz, 0, 1000, true);
    r.boolean("auto_lossy_color", c.auto_lossy_color);
}

void read_views(ObjectReader& r, ViewsConfig& v) {
    r.choice("layout", v.layout, layout_names);
    r.number("scale", v.scale, 0, 1, true);
    r.number("guard_band", v.guard_band, 0, 0.5);
    r.integer("face_size", v.face_size, 16, 16384);
    if (r.has("single")) {
        ObjectReader single = r.object("single");
        size2(single, "size", v.single_size, 1, 16384);
        single.number("fov_y_deg", v.single_fov_y_deg, 0, 179, true);
    }
    r.number("near_m", v.near_m, 0, 1e6, true);
    r.number("far_m", v.far_m, 0, 1e12, true);
    if (v.far_m <= v.near_m) r.error("far_m", "must be larger than near_m");
    r.choice("depth_convention", v.depth_convention, convention_names);
    r.choice("depth_range", v.depth_range, range_names);
    if (const json* refresh = r.raw("refresh")) {
        if (refresh->is_boolean() && !refresh->get<bool>()) {
            v.refresh.reset();
        } else if (!refresh->is_object()) {
            r.error("refresh", "expected false or {after_ms, max_s, color, color_entropy, depth, depth_entropy}");
        } else {
            ObjectReader f = r.object("refresh");
            RefreshConfig c;
            f.integer("after_ms", c.after_ms, 50, 60000);
            f.number("max_s", c.max_s, 0, 60, true);
            f.choice("color", c.color, color_names);
            f.choice("color_entropy", c.color_entropy, entropy_names);
            f.choice("depth", c.depth, depth_names);
            f.choice("depth_entropy", c.depth_entropy, entropy_names);
            v.refresh = c;
        }
    }
}

// PROTOCOL.md's parameter names; the server's announcement judges the rest.
bool is_parameter_name(const std::string& name) {
    return !name.empty() && name.size() <= 64 &&
           std::all_of(name.begin(), name.end(), [](unsigned char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

void read_parameters(ObjectReader& r, std::map<std::string, ParameterSetting>& out) {
    const json* v = r.raw("parameters");
    if (!v) return;
    if (!v->is_object()) return r.error("parameters", "expected an object {name: value}");
    ObjectReader named = r.object("parameters");
    std::map<std::string, ParameterSetting> parameters;
    for (const auto& [name, value_json] : v->items()) {
        const json& value = *named.raw(name.c_str());
        const char* where = name.c_str();
        ParameterSetting setting;
        if (!is_parameter_name(name)) {
            named.error(where, "a parameter's name is [a-z0-9_]+, at most 64 bytes");
            continue;
        }
        if (value.is_boolean()) {
            setting.shape = ParameterSetting::Shape::boolean;
            setting.value[0] = value.get<bool>() ? 1 : 0;
        } else if (value.is_number() && finite_number(value, setting.value[0])) {
            setting.shape = ParameterSetting::Shape::number;
        } else if (value.is_array() && numbers(value, 4, setting.value.data())) {
            setting.shape = ParameterSetting::Shape::plane;
        } else {
            named.error(where, "expected true/false, a finite number, or a plane [a, b, c, d]");
            continue;
        }
        parameters[name] = setting;
    }
    out = std::move(parameters);
}

void rgb(ObjectReader& r, const char* key, Vec3& out) {
    const json* v = r.raw(key);
    if (!v) return;
    Vec3 c{};
    if (!numbers(*v, 3, c.data()) || std::any_of(c.begin(), c.end(), [](double x) { return x < 0 || x > 100; }))
        return r.error(key, "expected [r, g, b], numbers in [0, 100]");
    out = c;
}

void read_lights(ObjectReader& r, std::optional<std::vector<LightConfig>>& out) {
    const json* v = r.raw("lights");
    if (!v) return;
    if (v->is_string() && *v == "head") {
        out.reset();
        return;
    }
    if (!v->is_array() || v->empty() || v->size() > 8) return r.error("lights", "expected \"head\" or a list of 1 to 8 lights");
    std::vector<LightConfig> lights;
    r.objects("lights", [&](ObjectReader& l, std::size_t) {
        LightConfig light;
        l.require("position");
        if (const json* p = l.raw("position")) {
            if (!numbers(*p, 4, light.position.data()))
                l.error("position", "expected [x, y, z, w] (w = 0: a direction towards the light)");
            else if (light.position[3] == 0 && light.position[0] == 0 && light.position[1] == 0 && light.position[2] == 0)
                l.error("position", "a directional light needs a direction");
        }
        rgb(l, "ambient", light.ambient);
        rgb(l, "diffuse", light.diffuse);
        rgb(l, "specular", light.specular);
        lights.push_back(light);
    });
    out = std::move(lights);
}

void read_scene(ObjectReader& r, SceneConfig& s) {
    regular_matrix(r, "to_room", s.to_room);
    r.integer("timestep", s.timestep, -1, 2147483647);
    if (const json* v = r.raw("hide")) {
        bool ok = v->is_array();
        if (ok)
            for (const auto& e : *v) ok = ok && e.is_string() && !e.get<std::string>().empty();
        if (!ok) r.error("hide", "expected an array of variant names");
        else s.hide = v->get<std::vector<std::string>>();
    }
    r.number("play_fps", s.play_fps, 0, 1000);
    read_parameters(r, s.parameters);
    read_lights(r, s.lights);
}

void read_tracking(ObjectReader& r, TrackingConfig& t) {
    r.choice("source", t.source, source_names);
    r.vec3("head", t.head);
    r.number("head_yaw_deg", t.head_yaw_deg, -360, 360);
    r.vec3("eye_offset_m", t.eye_offset_m);
    r.number("min_move_m", t.min_move_m, 0, 10);
    r.number("min_turn_deg", t.min_turn_deg, 0, 180);
    if (r.has("script")) {
        ObjectReader script = r.object("script");
        script.choice("path", t.script_path, script_names);
        script.number("period_s", t.script_period_s, 0, 3600, true);
        script.number("radius_m", t.script_radius_m, 0, 100);
    }
    r.integer("port", t.port, 1, 65535);
    r.string("bind", t.bind, true);
    r.integer("head_body", t.head_body, 0, 1000000);
    if (const json* v = r.raw("hand_body"); v && !v->is_null()) {
        int hand = 0;
        r.integer("hand_body", hand, 0, 1000000);
        t.hand_body = hand;
    }
    const bool given = r.has("tracker_to_room");
    r.matrix("tracker_to_room", t.tracker_to_room);
    if (given && !is_rigid(t.tracker_to_room))
        r.error("tracker_to_room", "not rigid: expected a rotation (orthonormal, det +1) and a translation");
    r.integer("timeout_ms", t.timeout_ms, 1, 3600000);
    r.number("predict_ms", t.predict_ms, 0, 100);
    if (const json* v = r.raw("allowed_sources")) {
        bool ok = v->is_array();
        if (ok)
            for (const auto& e : *v) ok = ok && e.is_string() && is_ip_literal(e.get<std::string>());
        if (!ok) r.error("allowed_sources", "expected an array of IP addresses (the tracking computers')");
        else t.allowed_sources = v->get<std::vector<std::string>>();
    }
}

void read_wand_script(ObjectReader& r, InteractionConfig& i) {
    const json* v = r.raw("script");
    if (!v || v->is_null()) return;
    ObjectReader script = r.object("script");
    script.boolean("repeat", i.script_repeat);
    script.require("steps");
    if (const json* steps = script.raw("steps"); steps && (!steps->is_array() || steps->empty() || steps->size() > 256))
        script.error("steps", "expected a list of 1 to 256 steps");
    script.objects("steps", [&](ObjectReader& s, std::size_t) {
        WandScriptStep step;
        s.number("for_s", step.for_s, 0, 3600, true);
        if (const json* axes = s.raw("axes")) {
            if (!numbers(*axes, 2, step.axes.data()) || std::abs(step.axes[0]) > 1 || std::abs(step.axes[1]) > 1)
                s.error("axes", "expected [x, y], each in [-1, 1]");
        }
        if (const json* buttons = s.raw("buttons")) {
            bool ok = buttons->is_array();
            if (ok)
                for (const auto& b : *buttons) ok = ok && b.is_number_integer() && b.get<int>() >= 0 && b.get<int>() <= 31;
            if (!ok) s.error("buttons", "expected a list of button numbers 0..31 held during the step");
            else
                for (const auto& b : *buttons) step.buttons |= 1u << b.get<int>();
        }
        s.vec3("position", step.position);
        s.number("yaw_deg", step.yaw_deg, -360, 360);
        s.number("pitch_deg", step.pitch_deg, -90, 90);
        i.script.push_back(step);
    });
}

void read_interaction(ObjectReader& r, InteractionConfig& i) {
    r.integer("wand_body", i.wand_body, 0, 1000000);
    const bool given = r.has("wand_to_pointer");
    r.matrix("wand_to_pointer", i.wand_to_pointer);
    if (given && !is_rigid(i.wand_to_pointer)) r.error("wand_to_pointer", "not rigid: expected a rotation and a translation");
    read_wand_script(r, i);
    r.choice("navigation", i.navigation, navigation_names);
    r.number("speed_mps", i.speed_mps, 0, 100, true);
    r.number("turn_dps", i.turn_dps, 0, 360, true);
    if (r.has("buttons")) {
        ObjectReader b = r.object("buttons");
        b.integer("grab", i.grab_button, 1, 31);
        b.integer("reset", i.reset_button, 1, 31);
        b.integer("menu", i.menu_button, 1, 31);
        b.integer("cut", i.cut_button, 1, 31);
        const std::set<int> distinct{i.grab_button, i.reset_button, i.menu_button, i.cut_button};
        if (distinct.size() != 4) r.error("buttons", "grab, reset, menu and cut need four distinct buttons");
    }
}

void read_display(ObjectReader& r, DisplayConfig& d) {
    r.number("rate_hz", d.rate_hz, 0, 1000, true);
    r.number("eye_separation_m", d.eye_separation_m, 0, 1);
    r.choice("stereo_mode", d.stereo_mode, stereo_names);
    r.boolean("fullscreen", d.fullscreen);
    r.boolean("vsync", d.vsync);
    r.choice("reprojection", d.reprojection, reprojection_names);
    r.choice("backend", d.backend, backend_names);
    unit_color(r, "background", d.background);
    r.integer("swap_timeout_ms", d.swap_timeout_ms, 1, 600000);
    r.string("snapshot_dir", d.snapshot_dir, true);
    if (const json* v = r.raw("swap_log"); v && !v->is_null()) {
        r.string("swap_log", d.swap_log, true);
        if (!d.swap_log.empty() && d.swap_log.find("{rank}") == std::string::npos)
            r.error("swap_log", "must contain {rank}: every display rank writes its own log");
    }
    r.number("link_indicator_s", d.link_indicator_s, 0, 3600);
    r.boolean("menu", d.menu);
    r.boolean("wand_ray", d.wand_ray);
}

void read_screen(ObjectReader& r, ScreenConfig& s) {
    for (const char* key : {"name", "node", "size", "bottom_left", "bottom_right", "top_left"}) r.require(key);
    r.string("name", s.name, true);
    const bool well_formed = std::all_of(s.name.begin(), s.name.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
    if (!s.name.empty() && !well_formed) r.error("name", "must match [A-Za-z0-9_-]+");
    r.integer("node", s.node, 1, 1000000);
    size2(r, "size", s.size, 1, 16384);
    r.vec3("bottom_left", s.bottom_left);
    r.vec3("bottom_right", s.bottom_right);
    r.vec3("top_left", s.top_left);
    r.choice("eye", s.eye, eye_names);
    r.string("monitor", s.monitor);
    using math::operator-;
    const Vec3 across = s.bottom_right - s.bottom_left, up = s.top_left - s.bottom_left;
    const double width = math::norm(across), height = math::norm(up);
    if (r.has("bottom_left") && r.has("bottom_right") && r.has("top_left")) {
        if (width < 1e-3 || height < 1e-3) r.error("top_left", "degenerate screen: its sides must be at least 1 mm");
        // Right angle within 1 mm over the screen's size: how far top_left leans along the bottom edge.
        else if (std::abs(math::dot(across, up)) / width > 1e-3) r.error("top_left", "not a rectangle: the corner at bottom_left is not a right angle (within 1 mm)");
    }
}

// Rules between keys: ranks, names, the screen-to-node map, eyes against the layout.
void cross_checks(const ClusterConfig& c, ConfigErrors& errors) {
    std::set<int> ranks;
    for (std::size_t i = 0; i < c.nodes.size(); ++i)
        if (c.nodes[i].rank > 0 && !ranks.insert(c.nodes[i].rank).second)
            errors.push_back({"/nodes/" + std::to_string(i) + "/rank", "rank " + std::to_string(c.nodes[i].rank) + " is listed twice"});
    for (std::size_t i = 0; i < c.nodes.size(); ++i)
        if (c.nodes[i].rank > int(c.nodes.size()))
            errors.push_back({"/nodes/" + std::to_string(i) + "/rank",
                              "ranks run 1.." + std::to_string(c.nodes.size()) + " (one per node), not " + std::to_string(c.nodes[i].rank)});
    std::set<std::string> names;
    std::set<int> nodes_with_screens;
    for (std::size_t i = 0; i < c.screens.size(); ++i) {
        const ScreenConfig& s = c.screens[i];
        const std::string where = "/screens/" + std::to_string(i);
        if (!s.name.empty() && !names.insert(s.name).second) errors.push_back({where + "/name", "'" + s.name + "' names another screen too"});
        if (s.node > 0 && !ranks.count(s.node))
            errors.push_back({where + "/node", "node " + std::to_string(s.node) + " is not listed in /nodes"});
        nodes_with_screens.insert(s.node);
        if (c.views.layout == Layout::single && s.eye != Eye::mono)
            errors.push_back({where + "/eye", "the single layout renders one view: left, right and stereo eyes need another layout"});
    }
    for (std::size_t i = 0; i < c.nodes.size(); ++i)
        if (c.nodes[i].rank > 0 && !nodes_with_screens.count(c.nodes[i].rank))
            errors.push_back({"/nodes/" + std::to_string(i), "node " + std::to_string(c.nodes[i].rank) + " has no screen"});
}

void read_status(ObjectReader& r, StatusConfig& s, const NamedFilesAt& files) {
    host_port(r, "listen", s.listen);
    existing_file(r, "token_file", s.token_file, files);
    if (const json* v = r.raw("allowed_hosts")) {
        bool ok = v->is_array();
        if (ok)
            for (const auto& e : *v) ok = ok && e.is_string() && !e.get<std::string>().empty() && e.get<std::string>().size() <= 253;
        if (!ok) r.error("allowed_hosts", "expected an array of host names");
        else s.allowed_hosts = v->get<std::vector<std::string>>();
    }
    r.boolean("insecure", s.insecure);
    if (s.insecure) return;
    // CONFIG.md §3a: /status and POST /settings drive the cluster; beyond loopback only with the token.
    if (serves_without_token(s))
        r.error("listen", "serving on " + s.listen.host + ", beyond loopback, needs status.token_file, or status.insecure: true");
    if (!s.token_file.empty() && files.which == NamedFiles::checked && r.has("token_file")) {
        std::error_code ec;
        if (fs::is_regular_file(s.token_file, ec)) check_token_file(r, s.token_file);
    }
}

void read_document(ObjectReader& root, ClusterConfig& c, const NamedFilesAt& base) {
    root.require("version");
    root.require("remote");
    root.require("nodes");
    root.require("screens");
    root.integer("version", c.version, 1, 1);
    root.string("name", c.name);
    if (root.has("remote")) {
        ObjectReader r = root.object("remote");
        read_remote(r, c.remote, base);
    }
    {
        ObjectReader r = root.object("codecs");
        read_codecs(r, c.codecs);
    }
    {
        ObjectReader r = root.object("views");
        read_views(r, c.views);
    }
    {
        ObjectReader r = root.object("scene");
        read_scene(r, c.scene);
    }
    {
        ObjectReader r = root.object("tracking");
        read_tracking(r, c.tracking);
    }
    {
        ObjectReader r = root.object("interaction");
        read_interaction(r, c.interaction);
    }
    {
        ObjectReader r = root.object("display");
        read_display(r, c.display);
    }
    root.objects("local_content", [&](ObjectReader& r, std::size_t) {
        LocalContent content;
        r.require("mesh");
        existing_file(r, "mesh", content.mesh, base, FileKind::mesh);
        regular_matrix(r, "to_room", content.to_room);
        if (r.has("color")) {
            Vec3 color{};
            unit_color(r, "color", color);
            content.color = color;
        }
        c.local_content.push_back(content);
    });
    {
        ObjectReader r = root.object("gateway");
        r.choice("tiles", c.gateway.tiles, tiles_names);
        r.integer("node_queue_frames", c.gateway.node_queue_frames, 1, 64);
        r.number("route_margin_m", c.gateway.route_margin_m, 0, 10);
    }
    if (const json* v = root.raw("nodes"); v && v->is_array() && v->empty()) root.error("nodes", "needs at least one node");
    root.objects("nodes", [&](ObjectReader& r, std::size_t) {
        NodeConfig node;
        r.require("rank");
        r.integer("rank", node.rank, 1, 1000000);
        r.string("host", node.host, true);
        c.nodes.push_back(node);
    });
    if (const json* v = root.raw("screens"); v && v->is_array() && v->empty()) root.error("screens", "needs at least one screen");
    root.objects("screens", [&](ObjectReader& r, std::size_t) {
        ScreenConfig screen;
        read_screen(r, screen);
        c.screens.push_back(screen);
    });
    {
        ObjectReader r = root.object("status");
        read_status(r, c.status, base);
    }
}

json matrix_json(const math::Mat4& m) { return json(std::vector<double>(m.begin(), m.end())); }

}  // namespace

const char* to_string(Layout layout) { return name_of(layout_names, layout); }
const char* to_string(NavigationMode mode) { return name_of(navigation_names, mode); }

LoadResult parse_config(const json& document, const fs::path& base_dir, NamedFiles files) {
    LoadResult result;
    if (!document.is_object()) {
        result.errors.push_back({"", "expected a JSON object"});
        return result;
    }
    ClusterConfig config;
    {
        ObjectReader root(&document, "", result.errors);
        read_document(root, config, {base_dir, files});
    }  // unknown keys are reported here
    // Rules between keys only once every key could be read: otherwise one typo reports twice.
    if (result.errors.empty()) cross_checks(config, result.errors);
    if (result.errors.empty()) result.config = std::move(config);
    return result;
}

LoadResult parse_config(std::string_view text, const fs::path& base_dir, NamedFiles files) {
    json doc;
    LoadResult refused;
    if (auto too_deep = json_depth_error(text)) {
        refused.errors.push_back({"", std::move(*too_deep)});
        return refused;
    }
    try {
        doc = json::parse(text.begin(), text.end());
    } catch (const json::parse_error& e) {
        // nlohmann's text starts "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
        std::string what = e.what();
        if (const auto colon = what.find("parse error"); colon != std::string::npos) what = what.substr(colon);
        refused.errors.push_back({"", what + " at byte " + std::to_string(e.byte)});
        return refused;
    } catch (const json::exception& e) {
        // Not a syntax error but as fatal: out_of_range.406, a number beyond a double ("1e999"), found by fuzz_config.
        std::string what = e.what();
        if (const auto end = what.find("] "); end != std::string::npos) what = what.substr(end + 2);
        refused.errors.push_back({"", what});
        return refused;
    }
    return parse_config(doc, base_dir, files);
}

std::optional<ClusterConfig> load_or_report(const fs::path& file, std::string_view program, int& exit_code, NamedFiles files) {
    std::string why;
    const auto loaded = load_config_file(file, &why, files);
    if (!loaded) {
        std::fprintf(stderr, "%.*s: %s\n", int(program.size()), program.data(), why.c_str());
        exit_code = 1;
        return std::nullopt;
    }
    if (!loaded->config) {
        for (const auto& e : loaded->errors) std::fprintf(stderr, "%s\n", e.line().c_str());
        exit_code = 2;
        return std::nullopt;
    }
    exit_code = 0;
    return loaded->config;
}

std::optional<LoadResult> load_config_file(const fs::path& file, std::string* why, NamedFiles files) {
    std::ifstream in(file, std::ios::binary);
    std::error_code ec;
    if (!in || fs::is_directory(file, ec)) {
        if (why) *why = "cannot read " + file.string();
        return std::nullopt;
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        if (why) *why = "cannot read " + file.string();
        return std::nullopt;
    }
    return parse_config(std::string_view(text.str()), fs::absolute(file).parent_path(), files);
}

json to_json(const ClusterConfig& c) {
    json j;
    j["version"] = c.version;
    if (!c.name.empty()) j["name"] = c.name;
    auto endpoint = [](const HostPort& hp) {
        return (hp.host.find(':') != std::string::npos ? "[" + hp.host + "]" : hp.host) + ":" + std::to_string(hp.port);
    };
    json& remote = j["remote"];
    remote["role"] = name_of(role_names, c.remote.role);
    remote["address"] = endpoint(c.remote.address);
    if (c.remote.tls) {
        json tls{{"ca_file", c.remote.tls->ca_file}};
        if (!c.remote.tls->cert_file.empty()) tls["cert_file"] = c.remote.tls->cert_file;
        if (!c.remote.tls->key_file.empty()) tls["key_file"] = c.remote.tls->key_file;
        if (!c.remote.tls->server_name.empty()) tls["server_name"] = c.remote.tls->server_name;
        remote["tls"] = tls;
    } else {
        remote["tls"] = nullptr;
    }
    remote["reconnect_ms"] = c.remote.reconnect_ms;
    remote["heartbeat_ms"] = c.remote.heartbeat_ms;
    remote["timeout_ms"] = c.remote.timeout_ms;
    if (c.remote.in_flight_auto())
        remote["requests_in_flight"] = "auto";
    else
        remote["requests_in_flight"] = c.remote.requests_in_flight;
    remote["insecure"] = c.remote.insecure;
    json leave_out = json::array();
    if (c.codecs.leave_out_background) leave_out.push_back("background");
    if (c.codecs.leave_out_unchanged) leave_out.push_back("unchanged");
    j["codecs"] = {{"color", name_of(color_names, c.codecs.color)},
                   {"color_entropy", name_of(entropy_names, c.codecs.color_entropy)},
                   {"jpeg_quality", c.codecs.jpeg_quality},
                   {"jpeg_subsampling", name_of(subsampling_names, c.codecs.jpeg_subsampling)},
                   {"depth", name_of(depth_names, c.codecs.depth)},
                   {"depth_entropy", name_of(entropy_names, c.codecs.depth_entropy)},
                   {"zfp_parameter", c.codecs.zfp_parameter},
                   {"tile_size", c.codecs.tile_size},
                   {"leave_out", leave_out},
                   {"auto", c.codecs.automatic},
                   {"auto_min_scale", c.codecs.auto_min_scale},
                   {"auto_target_hz", c.codecs.auto_target_hz},
                   {"auto_lossy_color", c.codecs.auto_lossy_color}};
    j["views"] = {{"layout", name_of(layout_names, c.views.layout)},
                  {"scale", c.views.scale},
                  {"guard_band", c.views.guard_band},
                  {"face_size", c.views.face_size},
                  {"single", {{"size", c.views.single_size}, {"fov_y_deg", c.views.single_fov_y_deg}}},
                  {"near_m", c.views.near_m},
                  {"far_m", c.views.far_m},
                  {"depth_convention", name_of(convention_names, c.views.depth_convention)},
                  {"depth_range", name_of(range_names, c.views.depth_range)},
                  {"refresh", c.views.refresh ? json{{"after_ms", c.views.refresh->after_ms},
                                                     {"max_s", c.views.refresh->max_s},
                                                     {"color", name_of(color_names, c.views.refresh->color)},
                                                     {"color_entropy", name_of(entropy_names, c.views.refresh->color_entropy)},
                                                     {"depth", name_of(depth_names, c.views.refresh->depth)},
                                                     {"depth_entropy", name_of(entropy_names, c.views.refresh->depth_entropy)}}
                                              : json(false)}};
    json parameters = json::object();
    for (const auto& [name, setting] : c.scene.parameters) {
        switch (setting.shape) {
            case ParameterSetting::Shape::boolean: parameters[name] = setting.value[0] != 0; break;
            case ParameterSetting::Shape::number: parameters[name] = setting.value[0]; break;
            case ParameterSetting::Shape::plane: parameters[name] = setting.value; break;
        }
    }
    json lights = "head";
    if (c.scene.lights) {
        lights = json::array();
        for (const LightConfig& l : *c.scene.lights)
            lights.push_back({{"position", l.position}, {"ambient", l.ambient}, {"diffuse", l.diffuse}, {"specular", l.specular}});
    }
    j["scene"] = {{"to_room", matrix_json(c.scene.to_room)}, {"timestep", c.scene.timestep}, {"hide", c.scene.hide},
                  {"play_fps", c.scene.play_fps},           {"parameters", parameters},      {"lights", lights}};
    const TrackingConfig& t = c.tracking;
    j["tracking"] = {{"source", name_of(source_names, t.source)},
                     {"head", t.head},
                     {"head_yaw_deg", t.head_yaw_deg},
                     {"eye_offset_m", t.eye_offset_m},
                     {"min_move_m", t.min_move_m},
                     {"min_turn_deg", t.min_turn_deg},
                     {"script", {{"path", name_of(script_names, t.script_path)}, {"period_s", t.script_period_s}, {"radius_m", t.script_radius_m}}},
                     {"port", t.port},
                     {"bind", t.bind},
                     {"head_body", t.head_body},
                     {"hand_body", t.hand_body ? json(*t.hand_body) : json(nullptr)},
                     {"tracker_to_room", matrix_json(t.tracker_to_room)},
                     {"timeout_ms", t.timeout_ms},
                     {"predict_ms", t.predict_ms},
                     {"allowed_sources", t.allowed_sources}};
    const InteractionConfig& i = c.interaction;
    json script = nullptr;
    if (!i.script.empty()) {
        json steps = json::array();
        for (const WandScriptStep& s : i.script) {
            json buttons = json::array();
            for (int b = 0; b < 32; ++b)
                if (s.buttons & (1u << b)) buttons.push_back(b);
            steps.push_back({{"for_s", s.for_s}, {"axes", s.axes}, {"buttons", buttons}, {"position", s.position},
                             {"yaw_deg", s.yaw_deg}, {"pitch_deg", s.pitch_deg}});
        }
        script = {{"repeat", i.script_repeat}, {"steps", steps}};
    }
    j["interaction"] = {{"wand_body", i.wand_body},
                        {"wand_to_pointer", matrix_json(i.wand_to_pointer)},
                        {"script", script},
                        {"navigation", name_of(navigation_names, i.navigation)},
                        {"speed_mps", i.speed_mps},
                        {"turn_dps", i.turn_dps},
                        {"buttons", {{"grab", i.grab_button}, {"reset", i.reset_button}, {"menu", i.menu_button}, {"cut", i.cut_button}}}};
    const DisplayConfig& d = c.display;
    j["display"] = {{"rate_hz", d.rate_hz},
                    {"eye_separation_m", d.eye_separation_m},
                    {"stereo_mode", name_of(stereo_names, d.stereo_mode)},
                    {"fullscreen", d.fullscreen},
                    {"vsync", d.vsync},
                    {"reprojection", name_of(reprojection_names, d.reprojection)},
                    {"backend", name_of(backend_names, d.backend)},
                    {"background", d.background},
                    {"swap_timeout_ms", d.swap_timeout_ms},
                    {"snapshot_dir", d.snapshot_dir},
                    {"swap_log", d.swap_log.empty() ? json(nullptr) : json(d.swap_log)},
                    {"link_indicator_s", d.link_indicator_s},
                    {"menu", d.menu},
                    {"wand_ray", d.wand_ray}};
    json content = json::array();
    for (const LocalContent& l : c.local_content) {
        json item{{"mesh", l.mesh}, {"to_room", matrix_json(l.to_room)}};
        if (l.color) item["color"] = *l.color;
        content.push_back(item);
    }
    j["local_content"] = content;
    j["gateway"] = {{"tiles", name_of(tiles_names, c.gateway.tiles)},
                    {"node_queue_frames", c.gateway.node_queue_frames},
                    {"route_margin_m", c.gateway.route_margin_m}};
    json nodes = json::array();
    for (const NodeConfig& n : c.nodes) {
        json node{{"rank", n.rank}};
        if (!n.host.empty()) node["host"] = n.host;
        nodes.push_back(node);
    }
    j["nodes"] = nodes;
    json screens = json::array();
    for (const ScreenConfig& s : c.screens) {
        json screen{{"name", s.name},          {"node", s.node},
                    {"size", s.size},          {"bottom_left", s.bottom_left},
                    {"bottom_right", s.bottom_right}, {"top_left", s.top_left},
                    {"eye", name_of(eye_names, s.eye)}};
        if (!s.monitor.empty()) screen["monitor"] = s.monitor;
        screens.push_back(screen);
    }
    j["screens"] = screens;
    j["status"] = {{"listen", endpoint(c.status.listen)}, {"allowed_hosts", c.status.allowed_hosts}, {"insecure", c.status.insecure}};
    if (!c.status.token_file.empty()) j["status"]["token_file"] = c.status.token_file;
    return j;
}

json default_config() {
    ClusterConfig c;
    c.name = "one wall";
    c.remote.address = {"127.0.0.1", 31337};
    c.nodes = {NodeConfig{1, ""}};
    // A 3.2 m × 2 m front wall, 1.5 m in front of a viewer standing at the origin.
    c.screens = {ScreenConfig{"front", 1, {1600, 1000}, {-1.6, 0.2, -1.5}, {1.6, 0.2, -1.5}, {-1.6, 2.2, -1.5}, Eye::mono, ""}};
    return to_json(c);
}

std::vector<std::string> insecure_exposures(const ClusterConfig& c) {
    std::vector<std::string> out;
    const RemoteConfig& r = c.remote;
    if (r.insecure && listens_without_mutual_tls(r))
        out.push_back("remote.insecure: the link listens on " + r.address.host +
                      " without mutual TLS: whoever connects and says HELLO first becomes the remote");
    if (c.status.insecure && serves_without_token(c.status))
        out.push_back("status.insecure: the status endpoint serves " + c.status.listen.host +
                      " without a token: whoever reaches it can read the status and change the settings");
    else if (c.status.insecure && !c.status.token_file.empty())
        out.push_back("status.insecure: the token file's length, characters and mode are not checked");
    return out;
}

std::string summary(const ClusterConfig& c) {
    return std::to_string(c.screens.size()) + " screen" + (c.screens.size() == 1 ? "" : "s") + " on " + std::to_string(c.nodes.size()) +
           " node" + (c.nodes.size() == 1 ? "" : "s") + ", layout " + to_string(c.views.layout);
}

}  // namespace hrr::config
