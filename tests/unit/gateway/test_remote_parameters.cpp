// The remote's parameters as the gateway keeps them, and scene.lights as LIGHTS: what is sent once a
// server's list is whole, after a reconnect and after a change; what a POST may set; and the lights
// that go out before a request (PROTOCOL.md "Parameters" and LIGHTS, CONFIG.md §3 scene.parameters,
// scene.lights).
#include <gtest/gtest.h>

#include "gateway/remote_parameters.hpp"
#include "gateway/scene_lights.hpp"

using namespace hrr;
using namespace hrr::gateway;
using protocol::ParameterInfo;
using protocol::ParameterKind;
using Shape = config::ParameterSetting::Shape;

namespace {
const ParameterInfo plane{0, 2, ParameterKind::plane, 0, 0, {0, 0, 0, 0}, "clip_plane", "Clip", ""};
const ParameterInfo level{1, 2, ParameterKind::integer, 0, 10, {3, 0, 0, 0}, "level", "Level", ""};
}  // namespace

TEST(RemoteParameters, TheWantedValuesGoOutOnceTheListIsWholeAndAgainOnTheNextLink) {
    RemoteParameters p;
    const ParameterSettings wanted{{"level", {Shape::number, {7, 0, 0, 0}}}, {"clip_plane", {Shape::plane, {0, 1, 0, -1}}},
                                   {"absent", {Shape::boolean, {1, 0, 0, 0}}}};
    EXPECT_TRUE(p.announced(level, wanted).empty()) << "one of two: the list is not whole";
    EXPECT_TRUE(p.newly_unknown(wanted).empty()) << "not before the list is whole";
    const auto sent = p.announced(plane, wanted);
    ASSERT_EQ(sent.size(), 2u);
    EXPECT_EQ(sent[0].parameter_id, 0u);  // by name: clip_plane is id 0
    EXPECT_EQ(sent[0].value, (protocol::ParameterValue{0, 1, 0, -1}));
    EXPECT_EQ(sent[1].parameter_id, 1u);
    EXPECT_EQ(p.newly_unknown(wanted), (std::vector<std::string>{"absent"}));
    EXPECT_TRUE(p.newly_unknown(wanted).empty()) << "logged once";
    ParameterInfo confirmed = level;
    confirmed.value = {7, 0, 0, 0};
    EXPECT_TRUE(p.announced(confirmed, wanted).empty()) << "a confirmation sends nothing";
    EXPECT_EQ(p.list().at(1).value[0], 7);
    p.link_up();
    EXPECT_FALSE(p.complete());
    ParameterInfo renumbered = plane;  // another server may number them otherwise
    renumbered.parameter_id = 1;
    ParameterInfo level_first = level;
    level_first.parameter_id = 0;
    p.announced(level_first, wanted);
    const auto again = p.announced(renumbered, wanted);
    ASSERT_EQ(again.size(), 2u);
    EXPECT_EQ(again[0].parameter_id, 1u) << "clip_plane is id 1 there";
}

TEST(RemoteParameters, APostIsJudgedAgainstTheListAndOnlyWhatChangedIsSent) {
    RemoteParameters p;
    const ParameterSettings none;
    EXPECT_EQ(p.problems(none, {{"level", {Shape::number, {1, 0, 0, 0}}}}).size(), 1u) << "nothing announced yet";
    p.announced(plane, none);
    p.announced(level, none);
    const ParameterSettings was{{"level", {Shape::number, {3, 0, 0, 0}}}};
    EXPECT_TRUE(p.problems(was, {{"level", {Shape::number, {10, 0, 0, 0}}}}).empty());
    const auto out_of_range = p.problems(was, {{"level", {Shape::number, {11, 0, 0, 0}}}});
    ASSERT_EQ(out_of_range.size(), 1u);
    EXPECT_NE(out_of_range[0].find("/scene/parameters/level"), std::string::npos);
    EXPECT_EQ(p.problems(was, {{"level", {Shape::boolean, {1, 0, 0, 0}}}}).size(), 1u) << "a bool for an integer";
    EXPECT_EQ(p.problems(was, {{"clip_plane", {Shape::plane, {0, 0, 2, 0}}}}).size(), 1u) << "a normal of length 2";
    EXPECT_EQ(p.problems(was, {{"clip_plane", {Shape::number, {0, 0, 0, 0}}}}).size(), 1u) << "a number for a plane";
    EXPECT_EQ(p.problems(was, {{"colour", {Shape::number, {0, 0, 0, 0}}}}).size(), 1u);
    const ParameterSettings unannounced_in_file{{"colour", {Shape::number, {0, 0, 0, 0}}}};
    EXPECT_TRUE(p.problems(unannounced_in_file, unannounced_in_file).empty()) << "what the POST does not change is not its business";
    const ParameterSettings next{{"level", {Shape::number, {3, 0, 0, 0}}}, {"clip_plane", {Shape::plane, {1, 0, 0, 0}}}};
    const auto sent = p.changed(was, next);
    ASSERT_EQ(sent.size(), 1u) << "level did not change";
    EXPECT_EQ(sent[0].parameter_id, 0u);
}

TEST(SceneLights, HeadLightsFollowTheEyesAndAListGoesOutOncePerLink) {
    SceneLights lights;
    const auto first = lights.before_request(std::nullopt, {0, 1.7, 0});
    ASSERT_TRUE(first);
    ASSERT_EQ(first->lights.size(), 1u);
    EXPECT_EQ(first->lights[0].position, (std::array<float, 4>{0, 1.7f, 0, 1})) << "a point light at the eyes, in the room";
    EXPECT_EQ(first->lights[0].diffuse[0], 0.9f);
    EXPECT_FALSE(lights.before_request(std::nullopt, {0, 1.7, 0})) << "the eyes did not move";
    EXPECT_TRUE(lights.before_request(std::nullopt, {0.1, 1.7, 0}));
    const std::vector<config::LightConfig> sun{config::LightConfig{{0, 1, 0.5, 0}, {0, 0, 0}, {1, 1, 1}, {0, 0, 0}}};
    const auto listed = lights.before_request(sun, {0.1, 1.7, 0});
    ASSERT_TRUE(listed);
    EXPECT_EQ(listed->lights[0].position[3], 0.0f) << "directional";
    EXPECT_FALSE(lights.before_request(sun, {0.5, 1.7, 0})) << "a list does not follow the eyes";
    lights.link_up();
    EXPECT_TRUE(lights.before_request(sun, {0.5, 1.7, 0})) << "a new link hears them again";
}
