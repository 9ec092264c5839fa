// The cluster config (CONFIG.md §3): defaults, the default file is valid,
// and a table of broken configs, each with the JSON pointer and reason its
// error must name.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "common/config/config_loader.hpp"
#include "common/config/json_depth.hpp"
#include "common/net/host_port.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr::config;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

json valid() {
    return json::parse(R"({
      "version": 1,
      "remote": {"role": "connect", "address": "127.0.0.1:4000"},
      "nodes": [{"rank": 1}, {"rank": 2}],
      "screens": [
        {"name": "front", "node": 1, "size": [1600, 1600], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [-1.5, 3, -1.5]},
        {"name": "floor", "node": 2, "size": [1600, 1600], "bottom_left": [-1.5, 0, 1.5], "bottom_right": [1.5, 0, 1.5], "top_left": [-1.5, 0, -1.5]}
      ]
    })");
}

ConfigErrors errors_of(const json& j) { return parse_config(j, fs::temp_directory_path()).errors; }

std::string all_lines(const ConfigErrors& errors) {
    std::string out;
    for (const auto& e : errors) out += e.line() + "\n";
    return out;
}

struct BrokenCase {
    const char* what;
    const char* patch;  // JSON Merge Patch applied to valid()
    const char* pointer;
    const char* reason_part;
};

const BrokenCase broken_cases[] = {
    {"missing version", R"({"version": null})", "/version", "required"},
    {"parameter name", R"({"scene": {"parameters": {"Clip Plane": true}}})", "/scene/parameters/Clip Plane", "[a-z0-9_]+"},
    {"parameter value", R"({"scene": {"parameters": {"clip_plane": [0, 0, 1]}}})", "/scene/parameters/clip_plane", "[a, b, c, d]"},
    {"parameter string", R"({"scene": {"parameters": {"level": "3"}}})", "/scene/parameters/level", "finite number"},
    {"lights word", R"({"scene": {"lights": "sun"}})", "/scene/lights", "\"head\""},
    {"nine lights", R"({"scene": {"lights": [{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]},{"position": [0,1,0,0]}]}})", "/scene/lights", "1 to 8"},
    {"light without direction", R"({"scene": {"lights": [{"position": [0, 0, 0, 0]}]}})", "/scene/lights/0/position", "needs a direction"},
    {"light colour", R"({"scene": {"lights": [{"position": [0, 2, 0, 1], "diffuse": [1, -1, 1]}]}})", "/scene/lights/0/diffuse", "[r, g, b]"},
    {"allowed source name", R"({"tracking": {"allowed_sources": ["tracker.local"]}})", "/tracking/allowed_sources", "IP addresses"},
    {"navigation mode", R"({"interaction": {"navigation": "swim"}})", "/interaction/navigation", "\"fly\", \"walk\", \"none\""},
    {"zero speed", R"({"interaction": {"speed_mps": 0}})", "/interaction/speed_mps", ""},
    {"turn too fast", R"({"interaction": {"turn_dps": 400}})", "/interaction/turn_dps", ""},
    {"same button twice", R"({"interaction": {"buttons": {"grab": 2}}})", "/interaction/buttons", "distinct"},
    {"button 0 is the trigger", R"({"interaction": {"buttons": {"menu": 0}}})", "/interaction/buttons/menu", "1..31"},
    {"pointer not rigid", R"({"interaction": {"wand_to_pointer": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})", "/interaction/wand_to_pointer", "rigid"},
    {"script without steps", R"({"interaction": {"script": {"repeat": true}}})", "/interaction/script/steps", "required"},
    {"script axis", R"({"interaction": {"script": {"steps": [{"axes": [0, 1.5]}]}}})", "/interaction/script/steps/0/axes", "[-1, 1]"},
    {"script button", R"({"interaction": {"script": {"steps": [{"buttons": [32]}]}}})", "/interaction/script/steps/0/buttons", "0..31"},
    {"version 2", R"({"version": 2})", "/version", "1..1"},
    {"unknown top-level key", R"({"remot": {}})", "/remot", "did you mean 'remote'?"},
    {"unknown nested key", R"({"remote": {"adress": "x:1"}})", "/remote/adress", "did you mean 'address'?"},
    {"bad role", R"({"remote": {"role": "dial"}})", "/remote/role", "\"connect\", \"listen\""},
    {"bad address", R"({"remote": {"address": "nowhere"}})", "/remote/address", "HOST:PORT"},
    {"port too large", R"({"remote": {"address": "h:70000"}})", "/remote/address", "port number"},
    {"no host: every address", R"({"status": {"listen": "[]:9100"}})", "/status/listen", "names no host"},
    {"no host for the link", R"({"remote": {"role": "listen", "address": "[]:31000"}})", "/remote/address", "names no host"},
    {"tls ca missing", R"({"remote": {"tls": {"ca_file": "/nonexistent/ca.pem"}}})", "/remote/tls/ca_file", "no such file"},
    {"tls not an object", R"({"remote": {"tls": 5}})", "/remote/tls", "expected null"},
    {"backoff reversed", R"({"remote": {"reconnect_ms": [500, 100]}})", "/remote/reconnect_ms", "first <= max"},
    {"too many in flight", R"({"remote": {"requests_in_flight": 17}})", "/remote/requests_in_flight", "1..16"},
    {"in flight, a word", R"({"remote": {"requests_in_flight": "many"}})", "/remote/requests_in_flight", "\"auto\""},
    {"jpeg quality 0", R"({"codecs": {"jpeg_quality": 0}})", "/codecs/jpeg_quality", "1..100"},
    {"tile size not x16", R"({"codecs": {"tile_size": 100}})", "/codecs/tile_size", "multiple of 16"},
    {"leave_out unknown", R"({"codecs": {"leave_out": ["sky"]}})", "/codecs/leave_out", "subset"},
    {"depth codec", R"({"codecs": {"depth": "png"}})", "/codecs/depth", "\"quant24\""},
    {"layout", R"({"views": {"layout": "cubemap4"}})", "/views/layout", "\"cubemap1+4/4\""},
    {"scale zero", R"({"views": {"scale": 0}})", "/views/scale", "(0, 1]"},
    {"far before near", R"({"views": {"near_m": 10, "far_m": 5}})", "/views/far_m", "larger than near_m"},
    {"single fov", R"({"views": {"single": {"fov_y_deg": 180}}})", "/views/single/fov_y_deg", "finite number"},
    {"singular scene", R"({"scene": {"to_room": [0,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})", "/scene/to_room", "singular"},
    {"scene matrix short", R"({"scene": {"to_room": [1, 0, 0]}})", "/scene/to_room", "16 finite numbers"},
    {"timestep -2", R"({"scene": {"timestep": -2}})", "/scene/timestep", "-1.."},
    {"tracking source", R"({"tracking": {"source": "vicon"}})", "/tracking/source", "\"dtrack\""},
    {"tracker not rigid", R"({"tracking": {"tracker_to_room": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})", "/tracking/tracker_to_room", "not rigid"},
    {"tracker mirrored", R"({"tracking": {"tracker_to_room": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})", "/tracking/tracker_to_room", "not rigid"},
    {"head not 3 numbers", R"({"tracking": {"head": [0, 1.7]}})", "/tracking/head", "3 finite numbers"},
    {"rate 0", R"({"display": {"rate_hz": 0}})", "/display/rate_hz", "(0, 1000]"},
    {"background out of range", R"({"display": {"background": [0, 0, 2]}})", "/display/background", "[0, 1]"},
    {"swap log without rank", R"({"display": {"swap_log": "swaps.csv"}})", "/display/swap_log", "{rank}"},
    {"reprojection", R"({"display": {"reprojection": "warp"}})", "/display/reprojection", "\"mesh-holes\""},
    {"gateway tiles", R"({"gateway": {"tiles": "both"}})", "/gateway/tiles", "\"forward\""},
    {"status listen", R"({"status": {"listen": "9100"}})", "/status/listen", "HOST:PORT"},
    {"token file missing", R"({"status": {"token_file": "/nonexistent/token"}})", "/status/token_file", "no such file"},
    {"no nodes", R"({"nodes": []})", "/nodes", "at least one node"},
    // CONFIG.md §3a: open to the network without authentication.
    {"status on every address, no token", R"({"status": {"listen": "0.0.0.0:9100"}})", "/status/listen", "needs status.token_file"},
    {"status on a host name, no token", R"({"status": {"listen": "head.example:9100"}})", "/status/listen", "or status.insecure: true"},
    {"status on v6 any, no token", R"({"status": {"listen": "[::]:9100"}})", "/status/listen", "beyond loopback"},
    {"plain listen on every address", R"({"remote": {"role": "listen", "address": "0.0.0.0:31000"}})", "/remote/address", "ca_file, cert_file and key_file"},
    {"listen on a host name", R"({"remote": {"role": "listen", "address": "head.example:31000"}})", "/remote/address", "remote.insecure"},
    {"allowed hosts not names", R"({"status": {"allowed_hosts": ["ok", 3]}})", "/status/allowed_hosts", "array of host names"},
    {"insecure not a boolean", R"({"status": {"insecure": "yes"}})", "/status/insecure", "true or false"},
    {"no screens", R"({"screens": []})", "/screens", "at least one screen"},
};

}  // namespace

TEST(Config, TheDefaultConfigIsValidAndCompleteAndRoundTrips) {
    const json d = default_config();
    const auto result = parse_config(d, fs::temp_directory_path());
    ASSERT_TRUE(result.errors.empty()) << all_lines(result.errors);
    ASSERT_TRUE(result.config);
    EXPECT_EQ(to_json(*result.config), d) << "every key written, and read back the same";
    for (const char* key : {"remote", "codecs", "views", "scene", "tracking", "display", "local_content", "gateway", "nodes", "screens", "status"})
        EXPECT_TRUE(d.contains(key)) << key;
}

TEST(Config, DefaultsFillWhatTheFileLeavesOut) {
    const auto result = parse_config(valid(), fs::temp_directory_path());
    ASSERT_TRUE(result.config) << all_lines(result.errors);
    const ClusterConfig& c = *result.config;
    EXPECT_EQ(c.codecs.color, ColorCodec::jpeg);
    EXPECT_EQ(c.codecs.depth, DepthCodec::quant24);
    EXPECT_EQ(c.codecs.depth_entropy, EntropyStage::lz4);
    EXPECT_TRUE(c.codecs.leave_out_background && c.codecs.leave_out_unchanged);
    EXPECT_EQ(c.views.depth_convention, DepthConvention::reversed);
    EXPECT_EQ(c.views.depth_range, DepthRange::zero_to_one);
    EXPECT_EQ(c.remote.reconnect_ms, (std::array<int, 2>{250, 10000}));
    EXPECT_EQ(c.remote.requests_in_flight, RemoteConfig::requests_in_flight_auto);
    EXPECT_DOUBLE_EQ(c.display.rate_hz, 60);
    EXPECT_EQ(c.tracking.head, (Vec3{0, 1.7, 0}));
    EXPECT_EQ(c.status.listen.port, 9100);
    EXPECT_EQ(summary(c), "2 screens on 2 nodes, layout screens");
}

TEST(Config, EachBrokenConfigNamesItsPointerAndReason) {
    for (const BrokenCase& c : broken_cases) {
        json j = valid();
        j.merge_patch(json::parse(c.patch));
        const auto errors = errors_of(j);
        const bool found = std::any_of(errors.begin(), errors.end(), [&](const ConfigError& e) {
            return e.pointer == c.pointer && e.reason.find(c.reason_part) != std::string::npos;
        });
        EXPECT_TRUE(found) << c.what << ": expected " << c.pointer << " (" << c.reason_part << "), got:\n" << all_lines(errors);
    }
}

TEST(Config, InteractionParametersAndLightsAreReadAndWrittenBack) {
    json j = valid();
    j.merge_patch(json::parse(R"({
        "scene": {"parameters": {"clip_plane": [0, 0, 1, -0.5], "shaded": false, "level": 3},
                  "lights": [{"position": [0, 3, 0, 1], "specular": [0, 0, 0]}]},
        "tracking": {"allowed_sources": ["10.0.0.7", "::1"]},
        "interaction": {"navigation": "walk", "speed_mps": 2.5, "buttons": {"grab": 5},
                        "script": {"repeat": false, "steps": [{"for_s": 2, "axes": [0, 1], "buttons": [0, 4]}]}}})"));
    const auto result = parse_config(j, fs::temp_directory_path());
    ASSERT_TRUE(result.errors.empty()) << all_lines(result.errors);
    const ClusterConfig& c = *result.config;
    using Shape = ParameterSetting::Shape;
    EXPECT_EQ(c.scene.parameters.at("clip_plane"), (ParameterSetting{Shape::plane, {0, 0, 1, -0.5}}));
    EXPECT_EQ(c.scene.parameters.at("shaded"), (ParameterSetting{Shape::boolean, {0, 0, 0, 0}}));
    EXPECT_EQ(c.scene.parameters.at("level"), (ParameterSetting{Shape::number, {3, 0, 0, 0}}));
    ASSERT_TRUE(c.scene.lights);
    ASSERT_EQ(c.scene.lights->size(), 1u);
    EXPECT_EQ(c.scene.lights->front().specular, (Vec3{0, 0, 0}));
    EXPECT_EQ(c.scene.lights->front().diffuse, (Vec3{0.9, 0.9, 0.9})) << "colours not given take CONFIG.md's defaults";
    EXPECT_EQ(c.tracking.allowed_sources, (std::vector<std::string>{"10.0.0.7", "::1"}));
    EXPECT_EQ(c.interaction.navigation, NavigationMode::walk);
    EXPECT_EQ(c.interaction.grab_button, 5);
    EXPECT_EQ(c.interaction.reset_button, 2);
    ASSERT_EQ(c.interaction.script.size(), 1u);
    EXPECT_EQ(c.interaction.script[0].buttons, 0b10001u);
    EXPECT_FALSE(c.interaction.script_repeat);
    // What the loader writes, it reads back to the same config.
    const auto again = parse_config(to_json(c), fs::temp_directory_path());
    ASSERT_TRUE(again.errors.empty()) << all_lines(again.errors);
    EXPECT_EQ(again.config->scene.parameters, c.scene.parameters);
    EXPECT_EQ(again.config->scene.lights, c.scene.lights);
    EXPECT_EQ(to_json(*again.config), to_json(c));
    EXPECT_FALSE(parse_config(valid(), fs::temp_directory_path()).config->scene.lights) << "\"head\" by default";
}

TEST(Config, ScreensMustBeRectanglesOnListedNodesWithUniqueNames) {
    auto with_screen = [](const char* field, json value) {
        json j = valid();
        j["screens"][1][field] = std::move(value);
        return errors_of(j);
    };
    auto names = [](const ConfigErrors& errors) { return all_lines(errors); };
    EXPECT_NE(names(with_screen("top_left", {-1.4, 0, -1.5})).find("/screens/1/top_left: not a rectangle"), std::string::npos);
    EXPECT_NE(names(with_screen("top_left", {-1.5, 0, 1.5})).find("/screens/1/top_left: degenerate"), std::string::npos);
    EXPECT_NE(names(with_screen("name", "front")).find("/screens/1/name: 'front' names another screen"), std::string::npos);
    EXPECT_NE(names(with_screen("name", "floor wall")).find("/screens/1/name: must match"), std::string::npos);
    EXPECT_NE(names(with_screen("node", 3)).find("/screens/1/node: node 3 is not listed"), std::string::npos);
    EXPECT_NE(names(with_screen("bottom_left", {0, "x", 0})).find("/screens/1/bottom_left: expected an array of 3 finite numbers"), std::string::npos);
    // Off by half a millimetre over 3 m: still a right angle.
    EXPECT_TRUE(with_screen("top_left", {-1.5005, 0, -1.5}).empty());
}

TEST(Config, NodesRunFromOneEachOnceAndEachHasAScreen) {
    json twice = valid();
    twice["nodes"][1]["rank"] = 1;
    EXPECT_NE(all_lines(errors_of(twice)).find("/nodes/1/rank: rank 1 is listed twice"), std::string::npos) << all_lines(errors_of(twice));
    json idle = valid();
    idle["nodes"].push_back({{"rank", 3}});
    EXPECT_NE(all_lines(errors_of(idle)).find("/nodes/2: node 3 has no screen"), std::string::npos) << all_lines(errors_of(idle));
    json gap = valid();
    gap["nodes"][1]["rank"] = 5;
    gap["screens"][1]["node"] = 5;
    EXPECT_NE(all_lines(errors_of(gap)).find("/nodes/1/rank: ranks run 1..2"), std::string::npos) << all_lines(errors_of(gap));
}

TEST(Config, StereoEyesNeedALayoutWithSeveralViews) {
    json j = valid();
    j["views"]["layout"] = "single";
    j["screens"][0]["eye"] = "left";
    EXPECT_NE(all_lines(errors_of(j)).find("/screens/0/eye: the single layout"), std::string::npos) << all_lines(errors_of(j));
}

TEST(Config, ASyntaxErrorIsOneLineWithItsByte) {
    const auto result = parse_config(std::string_view(R"({"version": 1,, })"), fs::temp_directory_path());
    ASSERT_EQ(result.errors.size(), 1u);
    EXPECT_EQ(result.errors[0].pointer, "");
    EXPECT_NE(result.errors[0].line().find("/: "), std::string::npos);
    EXPECT_NE(result.errors[0].line().find("at byte 15"), std::string::npos) << result.errors[0].line();
}

// Found by fuzz_config: nlohmann throws out_of_range, not parse_error, for a number no double holds.
TEST(Config, ANumberBeyondADoubleIsAnErrorNotACrash) {
    for (const char* text : {R"({"version": 1, "views": {"scale": 1e999}})", R"({"version": -3555e5555555})"}) {
        const auto result = parse_config(std::string_view(text), fs::temp_directory_path());
        EXPECT_FALSE(result.config) << text;
        ASSERT_EQ(result.errors.size(), 1u) << text;
        EXPECT_NE(result.errors[0].line().find("number overflow"), std::string::npos) << result.errors[0].line();
    }
}

TEST(Config, EveryErrorIsReportedNotOnlyTheFirst) {
    json j = valid();
    j.merge_patch(json::parse(R"({"codecs": {"jpeg_quality": 0, "tile_size": 100}, "display": {"rate_hz": -1}})"));
    EXPECT_GE(errors_of(j).size(), 3u) << all_lines(errors_of(j));
}

TEST(Config, FilesResolveAgainstTheConfigsDirectoryAndMustExist) {
    const hrr::test::TempDir temp("hrr-config");
    const fs::path& dir = temp.path();
    fs::create_directories(dir / "certs");
    std::ofstream(dir / "certs" / "ca.pem") << "not checked here";
    json j = valid();
    j["remote"]["tls"] = {{"ca_file", "certs/ca.pem"}};
    std::ofstream(dir / "cave.json") << j.dump();
    std::string why;
    const auto loaded = load_config_file(dir / "cave.json", &why);
    ASSERT_TRUE(loaded) << why;
    ASSERT_TRUE(loaded->config) << all_lines(loaded->errors);
    EXPECT_EQ(loaded->config->remote.tls->ca_file, (dir / "certs" / "ca.pem").string());
    EXPECT_FALSE(load_config_file(dir / "missing.json", &why));
    EXPECT_NE(why.find("cannot read"), std::string::npos);
}

TEST(Config, NearestNameSuggestsOnlyCloseKeys) {
    EXPECT_EQ(nearest_name("adress", {"role", "address", "tls"}), "address");
    EXPECT_EQ(nearest_name("frobnicate", {"role", "address", "tls"}), std::nullopt);
    EXPECT_EQ(json_pointer_token("a/b~c"), "a~1b~0c");
}

TEST(Config, LoopbackIsOneHundredTwentySevenSlashEightColonColonOneAndLocalhost) {
    for (const char* host : {"127.0.0.1", "127.255.0.9", "::1", "localhost", "LocalHost"}) EXPECT_TRUE(hrr::is_loopback_host(host)) << host;
    for (const char* host : {"0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "head.example", "localhost.example", "::ffff:127.0.0.1", ""})
        EXPECT_FALSE(hrr::is_loopback_host(host)) << host;
    EXPECT_TRUE(hrr::is_ip_literal("192.0.2.1"));
    EXPECT_TRUE(hrr::is_ip_literal("fe80::1"));
    EXPECT_FALSE(hrr::is_ip_literal("[::1]")) << "brackets belong to the endpoint, not the address";
    EXPECT_FALSE(hrr::is_ip_literal("cave01"));
}

TEST(Config, WhatOpensTheClusterIsAllowedWhenMarkedInsecureAndOnLoopback) {
    for (const char* patch : {R"({"status": {"listen": "0.0.0.0:9100", "insecure": true}})",
                              R"({"status": {"listen": "127.0.0.2:9100"}})",
                              R"({"status": {"listen": "localhost:9100"}})",
                              R"({"status": {"listen": "[::1]:9100"}})",
                              R"({"remote": {"role": "listen", "address": "0.0.0.0:31000", "insecure": true}})",
                              R"({"remote": {"role": "listen", "address": "127.0.0.1:31000"}})",
                              R"({"remote": {"role": "connect", "address": "render.example:31000"}})"}) {
        json j = valid();
        j.merge_patch(json::parse(patch));
        EXPECT_TRUE(errors_of(j).empty()) << patch << "\n" << all_lines(errors_of(j));
    }
    json open = valid();
    open.merge_patch(json::parse(R"({"status": {"listen": "0.0.0.0:9100", "insecure": true}, "remote": {"role": "listen", "address": "0.0.0.0:1", "insecure": true}})"));
    const auto c = parse_config(open, fs::temp_directory_path()).config;
    ASSERT_TRUE(c);
    EXPECT_EQ(insecure_exposures(*c).size(), 2u) << "each insecure key that lets something through says so at start";
    EXPECT_TRUE(insecure_exposures(*parse_config(valid(), fs::temp_directory_path()).config).empty());
}

// A directory of TLS files and a token, for the checks that look at named files.
struct NamedFilesDir {
    hrr::test::TempDir temp{"hrr-protected"};
    fs::path dir = temp.path();
    NamedFilesDir() {
        for (const char* name : {"ca.pem", "gateway.pem", "gateway.key"}) std::ofstream(dir / name) << "not read by the loader";
        token("0123456789abcdef0123", fs::perms::owner_read | fs::perms::owner_write);
    }
    void token(const std::string& content, fs::perms mode) {
        fs::remove(dir / "token");
        std::ofstream(dir / "token") << content;
        fs::permissions(dir / "token", mode);
    }
    ConfigErrors errors(const char* patch, NamedFiles files = NamedFiles::checked) const {
        json j = valid();
        j.merge_patch(json::parse(patch));
        return parse_config(j, dir, files).errors;
    }
};

TEST(Config, AListeningLinkBeyondLoopbackNeedsMutualTls) {
    NamedFilesDir files;
    EXPECT_TRUE(files.errors(R"({"remote": {"role": "listen", "address": "0.0.0.0:31000",
                                            "tls": {"ca_file": "ca.pem", "cert_file": "gateway.pem", "key_file": "gateway.key"}}})").empty());
    const auto server_only = files.errors(R"({"remote": {"role": "listen", "address": "0.0.0.0:31000",
                                                         "tls": {"ca_file": "ca.pem"}}})");
    ASSERT_EQ(server_only.size(), 1u) << all_lines(server_only);
    EXPECT_EQ(server_only[0].pointer, "/remote/address");
}

TEST(Config, TheTokenMustBeLongPrintableAndReadableByItsOwnerAlone) {
    NamedFilesDir files;
    const char* protected_endpoint = R"({"status": {"listen": "0.0.0.0:9100", "token_file": "token"}})";
    EXPECT_TRUE(files.errors(protected_endpoint).empty()) << all_lines(files.errors(protected_endpoint));
    const auto owner = fs::perms::owner_read | fs::perms::owner_write;
    const struct {
        const char* content;
        fs::perms mode;
        const char* reason;
    } weak[] = {
        {"short-token\n", owner, "at least 16 characters (it has 11)"},
        {"0123456789abcdef\x01", owner, "printable ASCII"},
        {"0123456789abcdef\xc3\xa9", owner, "printable ASCII"},
        {"0123456789abcdef0123", owner | fs::perms::group_read, "readable by group or others"},
        {"0123456789abcdef0123", owner | fs::perms::others_read, "readable by group or others"},
    };
    for (const auto& w : weak) {
        files.token(w.content, w.mode);
        const auto errors = files.errors(protected_endpoint);
        ASSERT_EQ(errors.size(), 1u) << w.reason << "\n" << all_lines(errors);
        EXPECT_EQ(errors[0].pointer, "/status/token_file");
        EXPECT_NE(errors[0].reason.find(w.reason), std::string::npos) << errors[0].reason;
        EXPECT_FALSE(errors[0].reason.find("0123456789") != std::string::npos) << "the token is never shown";
        // The nodes and --skip-files do not read it; insecure lets it through.
        EXPECT_TRUE(files.errors(protected_endpoint, NamedFiles::meshes_only).empty()) << w.reason;
        EXPECT_TRUE(files.errors(protected_endpoint, NamedFiles::skipped).empty()) << w.reason;
        EXPECT_TRUE(files.errors(R"({"status": {"listen": "0.0.0.0:9100", "token_file": "token", "insecure": true}})").empty()) << w.reason;
    }
    // Surrounding whitespace is not part of the token: 16 characters inside it are enough.
    files.token("  0123456789abcdef \n", owner);
    EXPECT_TRUE(files.errors(protected_endpoint).empty());
    // Followed through a link (whose own mode is 0777 on Linux): the mode that counts is the token's.
    fs::create_symlink(files.dir / "token", files.dir / "token-link");
    const char* through_link = R"({"status": {"listen": "0.0.0.0:9100", "token_file": "token-link"}})";
    files.token("0123456789abcdef0123", owner);
    EXPECT_TRUE(files.errors(through_link).empty()) << all_lines(files.errors(through_link));
    files.token("0123456789abcdef0123", owner | fs::perms::group_read);
    EXPECT_EQ(files.errors(through_link).size(), 1u);
}

TEST(Config, SkipFilesChecksEverythingButTheNamedFiles) {
    const char* patch = R"({"remote": {"role": "listen", "address": "0.0.0.0:31000",
                                       "tls": {"ca_file": "/nonexistent/ca.pem", "cert_file": "/nonexistent/c.pem", "key_file": "/nonexistent/k.pem"}},
                            "status": {"listen": "0.0.0.0:9100", "token_file": "/nonexistent/token"},
                            "local_content": [{"mesh": "/nonexistent/wand.obj"}]})";
    json j = valid();
    j.merge_patch(json::parse(patch));
    EXPECT_EQ(parse_config(j, fs::temp_directory_path(), NamedFiles::checked).errors.size(), 5u);
    EXPECT_TRUE(parse_config(j, fs::temp_directory_path(), NamedFiles::skipped).errors.empty());
    const auto node = parse_config(j, fs::temp_directory_path(), NamedFiles::meshes_only).errors;
    ASSERT_EQ(node.size(), 1u) << "a node loads its meshes, and needs neither the keys nor the token: " << all_lines(node);
    EXPECT_EQ(node[0].pointer, "/local_content/0/mesh");
    // What the files do not decide is checked all the same.
    j["status"].erase("token_file");
    EXPECT_EQ(parse_config(j, fs::temp_directory_path(), NamedFiles::skipped).errors.size(), 1u);
}

TEST(Config, TheServersNameDefaultsToTheHostItDials) {
    NamedFilesDir files;
    json j = valid();
    j["remote"] = {{"role", "connect"}, {"address", "render.example:31000"}, {"tls", {{"ca_file", "ca.pem"}}}};
    auto c = parse_config(j, files.dir).config;
    ASSERT_TRUE(c);
    EXPECT_EQ(c->remote.tls->server_name, "render.example");
    j["remote"]["address"] = "[fd00::7]:31000";
    EXPECT_EQ(parse_config(j, files.dir).config->remote.tls->server_name, "fd00::7") << "an address is matched as an address";
    j["remote"]["tls"]["server_name"] = "render-1.example";
    EXPECT_EQ(parse_config(j, files.dir).config->remote.tls->server_name, "render-1.example");
}

TEST(Config, NestingBeyondThirtyTwoLevelsIsRefusedBeforeItIsParsed) {
    const auto nested = [](int levels) {  // {"scene": {"hide": [[…]]}}: the outermost object is level 1
        return R"({"scene": {"hide": )" + std::string(levels - 2, '[') + std::string(levels - 2, ']') + "}}";
    };
    EXPECT_EQ(hrr::config::json_too_deep_at(nested(32)), std::nullopt);
    EXPECT_EQ(hrr::config::json_too_deep_at(nested(33)), std::optional<std::size_t>(19 + 30));
    EXPECT_EQ(hrr::config::json_too_deep_at(R"({"a": "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\"[[[[[["})"), std::nullopt) << "brackets in strings";
    const std::string deep = std::string(20000, '[') + std::string(20000, ']');
    const auto result = parse_config(std::string_view(deep), fs::temp_directory_path());
    ASSERT_EQ(result.errors.size(), 1u);
    EXPECT_EQ(result.errors[0].line(), "/: objects and arrays nest deeper than 32 levels at byte 32");
    const std::string objects = [] {
        std::string s;
        for (int i = 0; i < 10000; ++i) s += R"({"a":)";
        return s + "1" + std::string(10000, '}');
    }();
    EXPECT_EQ(parse_config(std::string_view(objects), fs::temp_directory_path()).errors.size(), 1u);
}

TEST(Config, AnInvalidValueIsTheOnlyLineItCauses) {
    for (const char* patch : {R"({"scene": {"hide": "rider", "play_fps": 2}})", R"({"codecs": {"leave_out": ["sky"], "auto": true}})"}) {
        json j = valid();
        j.merge_patch(json::parse(patch));
        const auto errors = errors_of(j);
        EXPECT_EQ(errors.size(), 1u) << patch << "\n" << all_lines(errors);
    }
}
