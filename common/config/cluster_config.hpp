#pragma once
// The display cluster's configuration as a typed model (../shared/CONFIG.md
// §3): every key, with its default. Loading and validating it is
// config_loader.hpp's job; everything else reads this.

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/math/mat4.hpp"
#include "common/net/host_port.hpp"

namespace hrr::config {

using Vec3 = std::array<double, 3>;

enum class LinkRole { connect, listen };
enum class ColorCodec { rgba8, jpeg };
enum class DepthCodec { f32, u24, quant24, quant16, zfp };
enum class EntropyStage { none, lz4, zstd };
enum class JpegSubsampling { s444, s422, s420 };
enum class Layout { screens, cubemap6, cubemap5, cubemap1_4_4, single };
enum class DepthConvention { standard, reversed };
enum class DepthRange { minus_one_to_one, zero_to_one };  // in the order of protocol::DepthRange (views/depth_convention.hpp maps them)
enum class TrackingSource { fixed, scripted, dtrack, json };  // "static" is a C++ keyword
enum class ScriptPath { orbit, sway };
enum class StereoMode { side_by_side, quad_buffer };
enum class Reprojection { asis, points, adaptive, mesh, mesh_holes };
enum class Backend { offscreen, gl };
enum class TileHandling { forward, decode };
enum class Eye { mono, left, right, stereo };
enum class NavigationMode { fly, walk, none };

struct TlsConfig {
    std::string ca_file;  // resolved against the config file's directory
    std::string cert_file;
    std::string key_file;
    std::string server_name;
};

struct RemoteConfig {
    LinkRole role = LinkRole::connect;
    HostPort address;
    std::optional<TlsConfig> tls;
    std::array<int, 2> reconnect_ms{250, 10000};  // first, max
    int heartbeat_ms = 1000;
    int timeout_ms = 5000;
    static constexpr int requests_in_flight_auto = 0;
    int requests_in_flight = requests_in_flight_auto;  // 1…16, or "auto" (gateway/in_flight_target.hpp)
    bool in_flight_auto() const { return requests_in_flight == requests_in_flight_auto; }
    bool insecure = false;  // CONFIG.md §3a: allows a plain listen beyond loopback
};

struct CodecConfig {
    ColorCodec color = ColorCodec::jpeg;
    EntropyStage color_entropy = EntropyStage::none;
    int jpeg_quality = 90;
    JpegSubsampling jpeg_subsampling = JpegSubsampling::s444;
    DepthCodec depth = DepthCodec::quant24;
    EntropyStage depth_entropy = EntropyStage::lz4;
    double zfp_parameter = 16;
    int tile_size = 256;
    bool leave_out_background = true;
    bool leave_out_unchanged = true;
    // codecs.auto: the gateway picks the chain (and, in the screens layout, views.scale) from the
    // measured link and remote (gateway/codec_policy.hpp); the keys above are where it starts.
    bool automatic = false;
    double auto_min_scale = 0.5;   // the quality floor: views.scale never below this
    double auto_target_hz = 10;    // below this remote rate, pixels (views.scale) are traded for frames/s
    bool auto_lossy_color = true;  // JPEG (at jpeg_quality) may be chosen; false: lossless colour only
};

// views.refresh (CONFIG.md §3): once the scene is still, the views once more at scale 1, losslessly.
struct RefreshConfig {
    int after_ms = 500;
    double max_s = 1.0;
    ColorCodec color = ColorCodec::rgba8;
    EntropyStage color_entropy = EntropyStage::lz4;
    DepthCodec depth = DepthCodec::f32;
    EntropyStage depth_entropy = EntropyStage::lz4;
    bool operator==(const RefreshConfig&) const = default;
};

struct ViewsConfig {
    Layout layout = Layout::screens;
    double scale = 1.0;
    // `screens`: each view requested over its screen grown by this fraction on every side (CONFIG.md §3), so
    // that a head that moved before the frame came still finds pixels up to the screen's edges.
    double guard_band = 0.05;
    int face_size = 1600;
    std::array<int, 2> single_size{1280, 720};
    double single_fov_y_deg = 60;
    double near_m = 0.05;
    double far_m = 1000;
    DepthConvention depth_convention = DepthConvention::reversed;
    DepthRange depth_range = DepthRange::zero_to_one;
    std::optional<RefreshConfig> refresh = RefreshConfig{};  // nullopt: `false`, never
    bool operator==(const ViewsConfig&) const = default;
};

// A value for one of the remote's parameters (scene.parameters), as the operator wrote it: its
// JSON shape is judged against the kind the server announces (PROTOCOL.md PARAMETER_INFO).
struct ParameterSetting {
    enum class Shape { boolean, number, plane };
    Shape shape = Shape::number;
    std::array<double, 4> value{};
    bool operator==(const ParameterSetting&) const = default;
};

// One light of scene.lights, in room metres (w = 0: xyz points towards a directional light).
struct LightConfig {
    std::array<double, 4> position{0, 0, 1, 0};
    Vec3 ambient{0.1, 0.1, 0.1};
    Vec3 diffuse{0.9, 0.9, 0.9};
    Vec3 specular{0.3, 0.3, 0.3};
    bool operator==(const LightConfig&) const = default;
};

struct SceneConfig {
    math::Mat4 to_room = math::identity();
    int timestep = -1;
    std::vector<std::string> hide;
    double play_fps = 0;
    std::map<std::string, ParameterSetting> parameters;  // by the parameter's name
    std::optional<std::vector<LightConfig>> lights;      // nullopt: "head", a point light at the eyes' midpoint
};

struct TrackingConfig {
    TrackingSource source = TrackingSource::fixed;
    Vec3 head{0, 1.7, 0};
    double head_yaw_deg = 0;
    Vec3 eye_offset_m{0, 0, 0};
    double min_move_m = 0.001;
    double min_turn_deg = 0.1;
    ScriptPath script_path = ScriptPath::orbit;
    double script_period_s = 8;
    double script_radius_m = 0.3;
    int port = 5000;
    std::string bind = "0.0.0.0";
    int head_body = 0;
    std::optional<int> hand_body;
    math::Mat4 tracker_to_room = math::identity();
    int timeout_ms = 500;
    double predict_ms = 0;  // the head and wand extrapolated this far past each tick (views/pose_prediction.hpp)
    std::vector<std::string> allowed_sources;  // IP addresses; empty: any
};

// One step of interaction.script: the wand held still at a place, with these axes and buttons, for a while.
struct WandScriptStep {
    double for_s = 1;
    std::array<double, 2> axes{0, 0};
    std::uint32_t buttons = 0;          // bit k: button k
    Vec3 position{0.2, 1.3, -0.3};      // the pointer's tip in the room
    double yaw_deg = 0;                 // pointing along -z turned counter-clockwise about +y
    double pitch_deg = 0;               // then up (positive) or down
};

struct InteractionConfig {
    int wand_body = 0;
    math::Mat4 wand_to_pointer = math::identity();
    std::vector<WandScriptStep> script;  // empty: the wand comes from tracking (dtrack 6df2, json "wand")
    bool script_repeat = true;
    NavigationMode navigation = NavigationMode::fly;
    double speed_mps = 1.0;
    double turn_dps = 45;
    int grab_button = 1, reset_button = 2, menu_button = 3, cut_button = 4;
};

struct DisplayConfig {
    double rate_hz = 60;
    double eye_separation_m = 0.065;
    StereoMode stereo_mode = StereoMode::side_by_side;
    bool fullscreen = true;
    bool vsync = true;
    Reprojection reprojection = Reprojection::adaptive;
    Backend backend = Backend::offscreen;
    Vec3 background{0, 0, 0};
    int swap_timeout_ms = 250;
    std::string snapshot_dir = "snapshots";  // relative: against the working directory
    std::string swap_log;                    // empty: none; contains "{rank}"
    double link_indicator_s = 2;
    bool menu = true;  // the wand's `menu` button may show the menu (hidden at start)
    bool wand_ray = true;  // the wand's ray, drawn as local content while the wand is tracked
};

struct LocalContent {
    std::string mesh;  // resolved against the config file's directory
    math::Mat4 to_room = math::identity();
    std::optional<Vec3> color;
};

struct GatewayConfig {
    TileHandling tiles = TileHandling::forward;
    int node_queue_frames = 3;
    double route_margin_m = 0.3;
};

struct NodeConfig {
    int rank = 0;
    std::string host;
};

struct ScreenConfig {
    std::string name;
    int node = 0;
    std::array<int, 2> size{0, 0};
    Vec3 bottom_left{}, bottom_right{}, top_left{};
    Eye eye = Eye::mono;
    std::string monitor;
};

struct StatusConfig {
    HostPort listen{"127.0.0.1", 9100};
    std::string token_file;  // empty: no token; resolved against the config file's directory
    std::vector<std::string> allowed_hosts;  // Host names a request may name besides IP literals and localhost
    bool insecure = false;                   // CONFIG.md §3a: allows no token beyond loopback, or a weak one
};

struct ClusterConfig {
    int version = 1;
    std::string name;
    RemoteConfig remote;
    CodecConfig codecs;
    ViewsConfig views;
    SceneConfig scene;
    TrackingConfig tracking;
    InteractionConfig interaction;
    DisplayConfig display;
    std::vector<LocalContent> local_content;
    GatewayConfig gateway;
    std::vector<NodeConfig> nodes;
    std::vector<ScreenConfig> screens;
    StatusConfig status;
};

const char* to_string(Layout layout);
const char* to_string(NavigationMode mode);

}  // namespace hrr::config
