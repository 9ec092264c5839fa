// Run-time settings (CONFIG.md §1, §5): SIGHUP reloads the file, which wins over earlier POSTs; only
// codecs, views, scene, display.eye_separation_m and gateway.tiles change; a refused file changes nothing.
#include <gtest/gtest.h>

#include <fstream>

#include "common/config/config_loader.hpp"
#include "gateway/settings_control.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr;
using namespace hrr::gateway;
using nlohmann::json;

namespace {

struct ConfigFile {
    test::TempDir temp{"hrr-settings"};
    std::filesystem::path dir = temp.path();
    std::filesystem::path path = dir / "cluster.json";
    void write(const json& j) const { std::ofstream(path) << j.dump(1); }
};

}  // namespace

TEST(SettingsControl, TheReloadedFileWinsOverEarlierPostsAndKeepsTheRest) {
    ConfigFile file;
    json document = config::default_config();
    file.write(document);
    auto start = config::parse_config(document, file.dir);
    ASSERT_TRUE(start.config);
    int applied = 0;
    SettingsControl settings(*start.config, file.path, [&](const RunningSettings&) {
        ++applied;
        return std::string("something");
    });
    ASSERT_TRUE(settings.post(json{{"codecs", {{"depth", "zfp"}}}}).applied);
    EXPECT_EQ(settings.effective()["codecs"]["depth"], "zfp");

    document["views"]["layout"] = "cubemap5";
    document["display"]["rate_hz"] = 30;  // not a run-time setting: the running one stays
    file.write(document);
    const auto reloaded = settings.reload();
    ASSERT_TRUE(reloaded.applied) << (reloaded.errors.empty() ? "" : reloaded.errors.front());
    EXPECT_EQ(settings.effective()["views"]["layout"], "cubemap5");
    EXPECT_EQ(settings.effective()["codecs"]["depth"], "quant24") << "the file wins over the earlier POST";
    EXPECT_EQ(settings.running().views.layout, config::Layout::cubemap5);
    EXPECT_FALSE(settings.effective().contains("display") && settings.effective()["display"].contains("rate_hz"))
        << "only the run-time settings run anew";
    EXPECT_EQ(applied, 2);

    std::ofstream(file.path) << "{\"version\": 1, \"codecs\": {\"depth\": \"f16\"}}";
    const auto refused = settings.reload();
    EXPECT_FALSE(refused.applied);
    EXPECT_FALSE(refused.errors.empty());
    EXPECT_EQ(settings.effective()["views"]["layout"], "cubemap5") << "a refused file changes nothing";
    EXPECT_EQ(applied, 2);

    std::filesystem::remove(file.path);
    EXPECT_FALSE(settings.reload().applied);
}

TEST(SettingsControl, APostTellsWhatItNamedASighupNothing) {
    ConfigFile file;
    json document = config::default_config();
    file.write(document);
    auto start = config::parse_config(document, file.dir);
    ASSERT_TRUE(start.config);
    std::vector<std::string> named;
    SettingsControl settings(*start.config, file.path, [&](const RunningSettings& next) {
        named = next.named;
        return std::string("something");
    });
    // The same scene.to_room as before: named all the same (CONFIG.md §4a: naming it resets navigation).
    ASSERT_TRUE(settings.post(json{{"scene", {{"to_room", start.config->scene.to_room}, {"parameters", {{"clip_plane", {0, 0, 1, 0}}}}}}}).applied);
    EXPECT_EQ(named, (std::vector<std::string>{"/scene", "/scene/parameters", "/scene/parameters/clip_plane", "/scene/to_room"}));
    EXPECT_TRUE(settings.running().named.empty()) << "what runs keeps no memory of the request";
    ASSERT_TRUE(settings.reload().applied);
    EXPECT_TRUE(named.empty()) << "a SIGHUP names nothing: only what it changes counts";
}
