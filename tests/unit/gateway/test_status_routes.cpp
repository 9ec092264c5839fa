// The status endpoint's routes with no socket (CONFIG.md §5): what each path answers, the token
// (header, cookie, the ?token= hand-over), refusals, and POST /settings through SettingsControl.
#include <gtest/gtest.h>

#include <fstream>

#include "common/config/config_loader.hpp"
#include "gateway/settings_control.hpp"
#include "gateway/status/access_token.hpp"
#include "gateway/status/status_routes.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr;
using namespace hrr::gateway;
using nlohmann::json;

namespace {

config::ClusterConfig default_cluster() {
    auto parsed = config::parse_config(config::default_config(), ".");
    EXPECT_TRUE(parsed.config) << (parsed.errors.empty() ? "" : parsed.errors.front().line());
    return *parsed.config;
}

std::string header(const HttpReply& r, const std::string& name) {
    for (const auto& [field, value] : r.headers)
        if (field == name) return value;
    return {};
}

struct Routes {
    config::ClusterConfig config = default_cluster();
    std::vector<std::string> applied;  // what SettingsControl handed on
    SettingsControl settings{config, "cluster.json", [this](const RunningSettings& next) {
                                 applied.push_back(config::to_string(next.views.layout));
                                 return std::string("views");
                             }};
    std::shared_ptr<const std::vector<std::uint8_t>> front_png;
    std::vector<std::string> actions;  // what POST /actions handed on
    AccessToken::Clock::time_point now{std::chrono::hours(100)};  // the routes' clock: tests move it
    std::string peer = "192.0.2.10";
    StatusRoutes routes;
    explicit Routes(std::optional<AccessToken> token = std::nullopt, std::vector<std::string> allowed_hosts = {})
        : routes(
              StatusContent{[] { return json{{"uptime_s", 1.5}}; },
                            [] { return std::string("hrr_uptime_seconds 1.5\n"); },
                            {"front"},
                            [this](const std::string& screen) { return screen == "front" ? front_png : nullptr; },
                            [this] { return settings.effective(); },
                            [this](std::string_view body) { return settings.post(body); },
                            [this](std::string_view action) {
                                if (action != "play" && action != "reset_navigation") return std::string("unknown action");
                                actions.emplace_back(action);
                                return std::string();
                            }},
              StatusAccess{std::move(token), std::move(allowed_hosts), [this] { return now; }}) {}
    HttpReply get(const std::string& target, const std::string& authorization = "", const std::string& cookie = "") {
        return routes({"GET", target, "", authorization, cookie, "", "127.0.0.1:9100", peer});
    }
    // Field by field: GCC 12 at -O1 under ASan warns of a disengaged optional moved into an aggregate.
    HttpReply get_for_host(const std::optional<std::string>& host) {
        HttpRequest request;
        request.method = "GET";
        request.target = "/status";
        request.host = host;
        request.peer = peer;
        return routes(request);
    }
    HttpReply post(const std::string& target, const std::string& body, const std::string& authorization = "",
                   const std::string& content_type = "application/json") {
        return routes({"POST", target, body, authorization, "", content_type, "localhost:9100", peer});
    }
};

}  // namespace

TEST(StatusRoutes, EachPathAnswersWithItsContentType) {
    Routes r;
    EXPECT_EQ(r.get("/status").status, 200u);
    EXPECT_EQ(json::parse(r.get("/status").body).at("uptime_s"), 1.5);
    EXPECT_EQ(r.get("/metrics").content_type, "text/plain; version=0.0.4; charset=utf-8");
    const HttpReply page = r.get("/");
    EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
    EXPECT_NE(page.body.find("/status"), std::string::npos) << "the page reads /status";
    EXPECT_EQ(page.body.find("http://"), std::string::npos) << "the page loads nothing from elsewhere";
    EXPECT_EQ(page.body.find("https://"), std::string::npos) << "the page loads nothing from elsewhere";
    EXPECT_EQ(r.get("/nope").status, 404u);
    EXPECT_EQ(r.post("/status", "{}").status, 405u);
    EXPECT_EQ(header(r.post("/status", "{}"), "Allow"), "GET");
}

TEST(StatusRoutes, SnapshotsAreKnownScreensWithAnImage) {
    Routes r;
    EXPECT_EQ(r.get("/snapshot/back.png").status, 404u) << "not a screen of the config";
    const HttpReply none_yet = r.get("/snapshot/front.png");
    EXPECT_EQ(none_yet.status, 404u);
    EXPECT_NE(none_yet.body.find("no image yet"), std::string::npos);
    r.front_png = std::make_shared<const std::vector<std::uint8_t>>(std::vector<std::uint8_t>{0x89, 'P', 'N', 'G'});
    const HttpReply image = r.get("/snapshot/front.png");
    EXPECT_EQ(image.status, 200u);
    EXPECT_EQ(image.content_type, "image/png");
    EXPECT_EQ(image.body, std::string("\x89PNG"));
    EXPECT_EQ(r.get("/snapshot/.png").status, 404u);
    const HttpReply not_utf8 = r.get("/snapshot/\xff\xfe.png");  // a peer's bytes in the answer: replaced, never thrown
    EXPECT_EQ(not_utf8.status, 404u);
    EXPECT_NE(not_utf8.body.find("no screen"), std::string::npos);
    EXPECT_EQ(r.get("/snapshot/front").status, 404u);
}

TEST(StatusRoutes, ATokenGuardsEveryPathByHeaderOrCookie) {
    Routes r{AccessToken("s3cret token")};
    for (const char* path : {"/", "/status", "/metrics", "/settings", "/snapshot/front.png"}) {
        r.now += std::chrono::minutes(1);  // the wrong tokens of one path alone in their minute: none is locked out here
        EXPECT_EQ(r.get(path).status, 401u) << path;
        EXPECT_EQ(r.get(path, "Bearer wrong").status, 401u) << path;
        EXPECT_EQ(r.get(path, "Bearer s3cret").status, 401u) << "a prefix is not the token: " << path;
        EXPECT_EQ(r.get(path, "Basic s3cret token").status, 401u) << path;
        EXPECT_NE(r.get(path, "Bearer s3cret token").status, 401u) << path;
        EXPECT_NE(r.get(path, "bearer   s3cret token ").status, 401u) << "the scheme in any case: " << path;
    }
    EXPECT_EQ(header(r.get("/status"), "WWW-Authenticate"), "Bearer realm=\"hrr-gateway\"");
    EXPECT_EQ(r.post("/settings", R"({"views": {"layout": "cubemap5"}})").status, 401u);
    EXPECT_TRUE(r.applied.empty()) << "nothing changed without the token";

    // A browser: /?token= sets the cookie and goes on to the page without the token in its address.
    EXPECT_EQ(r.get("/?token=wrong").status, 401u);
    const HttpReply handover = r.get("/?token=s3cret%20token");
    EXPECT_EQ(handover.status, 303u);
    EXPECT_EQ(header(handover, "Location"), "/");
    const std::string cookie = header(handover, "Set-Cookie");
    EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
    EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos);
    EXPECT_EQ(cookie.find("s3cret"), std::string::npos) << "the cookie holds an HMAC of its expiry, not the token";
    EXPECT_NE(cookie.find("Max-Age=43200"), std::string::npos);
    const std::string pair = cookie.substr(0, cookie.find(';'));
    EXPECT_EQ(r.get("/status", "", pair).status, 200u);
    EXPECT_EQ(r.get("/status", "", "theme=dark; " + pair).status, 200u);
    EXPECT_EQ(r.get("/status", "", pair + "0").status, 401u);
    EXPECT_EQ(r.get("/status", "", "hrr_token=").status, 401u);
}

TEST(StatusRoutes, ATokenInTheAddressMayHoldAPlusAsItIs) {
    Routes r{AccessToken("a+b/c=")};
    EXPECT_EQ(r.get("/?token=a+b/c=").status, 303u);
    EXPECT_EQ(r.get("/?token=a%2Bb%2Fc%3D").status, 303u);
    EXPECT_EQ(r.get("/?token=a b/c=").status, 401u);
    EXPECT_EQ(header(r.get("/?token=nope"), "WWW-Authenticate"), "Bearer realm=\"hrr-gateway\"");
}

TEST(StatusRoutes, PostSettingsNeedsAJsonContentType) {
    Routes r;
    // A page elsewhere can post text/plain or a form without a preflight: refused, nothing changes.
    EXPECT_EQ(r.post("/settings", R"({"views": {"layout": "cubemap5"}})", "", "text/plain").status, 415u);
    EXPECT_EQ(r.post("/settings", R"({"views": {"layout": "cubemap5"}})", "", "").status, 415u);
    EXPECT_TRUE(r.applied.empty());
    EXPECT_EQ(r.post("/settings", R"({"views": {"layout": "cubemap5"}})", "", "application/json; charset=utf-8").status, 200u);
}

TEST(StatusRoutes, AnUnprotectedEndpointIgnoresTokenParameters) {
    Routes r;
    EXPECT_EQ(r.get("/?token=anything").status, 200u);
}

TEST(AccessToken, ComesFromItsFileWithoutSurroundingWhitespace) {
    const test::TempDir temp("hrr-token-test");
    const auto& dir = temp.path();
    std::ofstream(dir / "token") << "  abc123\n\n";
    const AccessToken token = AccessToken::from_file(dir / "token");
    EXPECT_TRUE(token.matches("abc123"));
    EXPECT_FALSE(token.matches("abc123\n"));
    std::ofstream(dir / "empty") << " \n";
    EXPECT_THROW(AccessToken::from_file(dir / "empty"), std::runtime_error);
    EXPECT_THROW(AccessToken::from_file(dir / "missing"), std::runtime_error);
}

TEST(StatusRoutes, PostSettingsMergesValidatesAndAnswersTheEffectiveSettings) {
    Routes r;
    const HttpReply changed = r.post("/settings", R"({"views": {"layout": "cubemap1+4/4", "face_size": 800}, "codecs": {"jpeg_quality": 70}})");
    ASSERT_EQ(changed.status, 200u) << changed.body;
    const json effective = json::parse(changed.body);
    EXPECT_EQ(effective["views"]["layout"], "cubemap1+4/4");
    EXPECT_EQ(effective["views"]["face_size"], 800);
    EXPECT_EQ(effective["codecs"]["jpeg_quality"], 70);
    EXPECT_EQ(effective["codecs"]["color"], "jpeg") << "what the patch leaves out stays";
    EXPECT_EQ(r.applied, std::vector<std::string>{"cubemap1+4/4"});
    EXPECT_EQ(json::parse(r.get("/settings").body), effective);

    // RFC 7386: null removes a key, so it falls back to its default.
    ASSERT_EQ(r.post("/settings", R"({"codecs": {"jpeg_quality": null}})").status, 200u);
    EXPECT_EQ(json::parse(r.get("/settings").body)["codecs"]["jpeg_quality"], 90);
}

TEST(StatusRoutes, PostSettingsRefusesWhatIsNotARunTimeSettingOrNotValid) {
    Routes r;
    const auto errors = [&](const std::string& body) {
        const HttpReply reply = r.post("/settings", body);
        EXPECT_EQ(reply.status, 400u) << body;
        return json::parse(reply.body).at("errors").get<std::vector<std::string>>();
    };
    EXPECT_EQ(errors(R"({"nodes": []})"),
              std::vector<std::string>{"/nodes: not a run-time setting (codecs, views, scene, display.eye_separation_m, gateway.tiles)"});
    EXPECT_EQ(errors(R"({"gateway": {"node_queue_frames": 5}})"),
              std::vector<std::string>{"/gateway/node_queue_frames: not a run-time setting (of gateway, only tiles is)"});
    EXPECT_EQ(errors(R"({"gateway": "decode"})"), std::vector<std::string>{"/gateway: expected an object holding tiles"});
    EXPECT_EQ(errors(R"({"display": {"rate_hz": 30}})"),
              std::vector<std::string>{"/display/rate_hz: not a run-time setting (of display, only eye_separation_m is)"});
    EXPECT_EQ(errors(R"({"codecs": {"jpeg_quality": 0}})"), std::vector<std::string>{"/codecs/jpeg_quality: expected an integer in 1..100, not 0"});
    const auto typo = errors(R"({"views": {"layuot": "screens"}})");
    ASSERT_EQ(typo.size(), 1u);
    EXPECT_NE(typo[0].find("/views/layuot: unknown key; did you mean 'layout'?"), std::string::npos) << typo[0];
    EXPECT_EQ(errors("[1, 2]").size(), 1u);
    EXPECT_EQ(errors("{not json").front(), "/: the body is not JSON");
    EXPECT_TRUE(r.applied.empty()) << "a refused patch changes nothing";
    EXPECT_EQ(json::parse(r.get("/settings").body)["codecs"]["jpeg_quality"], 90);
}

TEST(StatusRoutes, AHostThatIsNotAnAddressLocalhostOrAllowedIsRefusedBeforeAnythingElse) {
    Routes r{AccessToken("s3cret token 0123"), {"Head.Example.", "cave-head"}};
    const auto status_for = [&](const std::optional<std::string>& host) { return r.get_for_host(host).status; };
    // Without the token these reach the token check (401); a foreign name never gets that far.
    for (const char* host : {"127.0.0.1", "127.0.0.1:9100", "localhost", "LOCALHOST:80", "localhost.", "[::1]:9100", "[fe80::1]",
                             "192.0.2.1", "head.example", "HEAD.EXAMPLE:9100", "head.example.", "cave-head:9100"})
        EXPECT_EQ(status_for(host), 401u) << host;
    for (const char* host : {"evil.example", "evil.example:9100", "head.example.evil", "localhost.evil", "cave-head2", "[evil]", ":9100"})
        EXPECT_EQ(status_for(host), 403u) << host;
    EXPECT_EQ(status_for(std::nullopt), 400u);
    EXPECT_EQ(status_for(""), 400u);
    // And without a token, a listed or literal host gets its answer.
    Routes open{std::nullopt, {"cave-head"}};
    EXPECT_EQ(open.get_for_host("127.0.0.1").status, 200u);
    EXPECT_EQ(open.get_for_host("localhost:9100").status, 200u);
    EXPECT_EQ(open.get_for_host("cave-head").status, 200u);
    EXPECT_EQ(open.get_for_host("rebound.example").status, 403u) << "DNS rebinding: the page's own name";
}

TEST(StatusRoutes, TenWrongTokensInAMinuteLockAnAddressOutUntilTheRightOneOrTheMinuteHasPassed) {
    Routes r{AccessToken("s3cret token 0123")};
    for (int i = 0; i < 10; ++i) {
        EXPECT_EQ(r.get("/status", "Bearer guess" + std::to_string(i)).status, 401u) << i;
        r.now += std::chrono::seconds(5);
    }
    EXPECT_EQ(r.get("/status", "Bearer guess10").status, 429u) << "the 11th";
    EXPECT_EQ(r.get("/status").status, 429u) << "no token from a locked-out address";
    EXPECT_EQ(r.get("/?token=guess").status, 429u) << "the address bar counts as a try";
    EXPECT_EQ(r.get("/status", "Bearer s3cret token 0123").status, 200u) << "the right token always passes";
    // Another address is not held up by this one.
    r.peer = "192.0.2.11";
    EXPECT_EQ(r.get("/status", "Bearer guess").status, 401u);
    EXPECT_EQ(r.get("/status").status, 401u);
    // A minute after the tries, the first address may try again.
    r.peer = "192.0.2.10";
    r.now += std::chrono::seconds(61);
    EXPECT_EQ(r.get("/status").status, 401u);
    EXPECT_EQ(r.get("/status", "Bearer guess").status, 401u);
    // Requests without any token are not tries: they never lock an address out; nor does a cookie this
    // gateway did not make (a page left open across a restart polls with its old one).
    for (int i = 0; i < 50; ++i) ASSERT_EQ(r.get("/metrics").status, 401u) << i;
    for (int i = 0; i < 50; ++i) ASSERT_EQ(r.get("/metrics", "", "hrr_token=99999." + std::string(64, 'a')).status, 401u) << i;
    for (int i = 0; i < 50; ++i) ASSERT_EQ(r.get("/metrics", "", "hrr_token=garbage").status, 401u) << i;
}

TEST(StatusRoutes, TheCookieIsAnHmacOfItsExpiryValidTwelveHoursUnderThisGatewaysKey) {
    Routes r{AccessToken("s3cret token 0123")};
    const std::string set_cookie = header(r.get("/?token=s3cret%20token%200123"), "Set-Cookie");
    const std::string cookie = set_cookie.substr(0, set_cookie.find(';'));
    EXPECT_EQ(r.get("/status", "", cookie).status, 200u);
    r.now += std::chrono::hours(12) - std::chrono::seconds(1);
    EXPECT_EQ(r.get("/status", "", cookie).status, 200u) << "valid for 12 h";
    r.now += std::chrono::seconds(1);
    EXPECT_EQ(r.get("/status", "", cookie).status, 401u) << "expired";
    // Another gateway (or this one restarted) made another key: the same token, a cookie worth nothing there.
    Routes restarted{AccessToken("s3cret token 0123")};
    restarted.now = r.now - std::chrono::hours(1);
    EXPECT_EQ(restarted.get("/status", "", cookie).status, 401u);
    // A forged expiry does not carry the HMAC of its own.
    const auto dot = cookie.find('.');
    const std::string forged = "hrr_token=99999999999" + cookie.substr(dot);
    EXPECT_EQ(r.get("/status", "", forged).status, 401u);
    // An expiry beyond 12 h from now cannot be made here; one that claims it is refused all the same.
    EXPECT_EQ(r.get("/status", "", "hrr_token=abc.def").status, 401u);
}

TEST(StatusRoutes, APostNestedTwentyThousandDeepIsRefusedAndNothingChanges) {
    Routes r;
    const std::string arrays = std::string(20000, '[') + std::string(20000, ']');
    std::string objects;
    for (int i = 0; i < 10000; ++i) objects += R"({"codecs":)";
    objects += "1" + std::string(10000, '}');
    for (const std::string& body : {arrays, objects, R"({"scene": {"hide": )" + std::string(31, '[') + std::string(31, ']') + "}}"}) {
        const HttpReply reply = r.post("/settings", body);
        EXPECT_EQ(reply.status, 400u);
        const auto errors = json::parse(reply.body).at("errors");
        ASSERT_EQ(errors.size(), 1u) << reply.body;
        EXPECT_NE(errors[0].get<std::string>().find("nest deeper than 32 levels"), std::string::npos) << errors[0];
    }
    // 32 levels are allowed (then refused for what they say, not for their depth).
    const HttpReply at_limit = r.post("/settings", R"({"scene": {"hide": )" + std::string(30, '[') + std::string(30, ']') + "}}");
    EXPECT_EQ(at_limit.status, 400u);
    EXPECT_EQ(at_limit.body.find("nest deeper"), std::string::npos) << at_limit.body;
    EXPECT_TRUE(r.applied.empty());
}

TEST(StatusRoutes, AnInvalidSettingIsTheOnlyErrorLine) {
    Routes r;
    const HttpReply reply = r.post("/settings", R"({"scene": {"hide": "rider"}})");
    ASSERT_EQ(reply.status, 400u);
    EXPECT_EQ(json::parse(reply.body).at("errors"), json::array({"/scene/hide: expected an array of variant names"}));
}

TEST(WrongTokenLimiter, RemembersABoundedNumberOfAddresses) {
    WrongTokenLimiter limiter;
    const AccessToken::Clock::time_point t0{std::chrono::hours(1)};
    for (std::size_t i = 0; i < 10; ++i) limiter.note_wrong("198.51.100.1", t0);
    for (std::size_t i = 0; i < 3 * WrongTokenLimiter::max_addresses; ++i)
        limiter.note_wrong("203.0.113." + std::to_string(i), t0 + std::chrono::milliseconds(i));
    EXPECT_LE(limiter.addresses(), WrongTokenLimiter::max_addresses);
    EXPECT_FALSE(limiter.locked_out("203.0.113.0", t0)) << "one try is not ten";
    // Past the minute, everything is forgotten when room is needed.
    limiter.note_wrong("192.0.2.99", t0 + std::chrono::minutes(5));
    EXPECT_EQ(limiter.addresses(), 1u);
}

// CONFIG.md §5: POST /settings takes the set SIGHUP reloads, gateway.tiles included, and GET shows it.
TEST(StatusRoutes, PostSettingsTakesGatewayTilesAsSighupDoes) {
    Routes r;
    EXPECT_EQ(json::parse(r.get("/settings").body).at("gateway").at("tiles"), "forward");
    const HttpReply changed = r.post("/settings", R"({"gateway": {"tiles": "decode"}})");
    ASSERT_EQ(changed.status, 200u) << changed.body;
    EXPECT_EQ(json::parse(changed.body).at("gateway").at("tiles"), "decode");
    EXPECT_EQ(r.settings.running().tiles, config::TileHandling::decode);
    const json shown = json::parse(r.get("/settings").body);
    for (const char* pointer : run_time_settings) EXPECT_TRUE(shown.contains(json::json_pointer(pointer))) << pointer;
    EXPECT_EQ(shown.size(), 5u) << shown.dump() << ": codecs, views, scene, display, gateway and nothing else";
}

TEST(StatusRoutes, ActionsAreTakenAsJsonAndAnythingElseIs400) {
    Routes r;
    const HttpReply done = r.post("/actions", R"({"action": "reset_navigation"})");
    EXPECT_EQ(done.status, 200u) << done.body;
    EXPECT_EQ(json::parse(done.body).at("action"), "reset_navigation");
    EXPECT_EQ(r.actions, (std::vector<std::string>{"reset_navigation"}));
    for (const char* bad : {R"({"action": "fly"})", R"({"action": 3})", R"({"act": "play"})", R"({"action": "play", "speed": 2})", "[]", "play"}) {
        const HttpReply refused = r.post("/actions", bad);
        EXPECT_EQ(refused.status, 400u) << bad;
        EXPECT_TRUE(json::parse(refused.body).at("errors").is_array()) << refused.body;
    }
    EXPECT_EQ(r.actions.size(), 1u) << "nothing refused was acted on";
    EXPECT_EQ(r.post("/actions", R"({"action": "play"})", "", "text/plain").status, 415u) << "no form may post an action";
    EXPECT_EQ(r.get("/actions").status, 405u);
}
