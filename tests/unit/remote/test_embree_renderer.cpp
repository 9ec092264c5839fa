// The Embree renderer against analytic answers: a plane's depth is OpenGL's
// window depth for its distance, background is exactly far in both
// conventions, hidden variants vanish, and light comes from the headlight.
#include <gtest/gtest.h>

#include <cmath>

#include "common/math/camera.hpp"
#include "tests/support/protocol_samples.hpp"
#include "remote/render/embree_renderer.hpp"
#include "remote/render/view_rays.hpp"

using namespace hrr;
using namespace hrr::remote;

namespace {

TriangleMesh quad(const std::string& name, float z, float half) {
    return TriangleMesh{name, {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}}, {{0, 1, 2}, {0, 2, 3}}};
}


}  // namespace

TEST(EmbreeRenderer, PlaneDepthIsOpenGLsWindowDepth) {
    ThreadPool pool(2);
    const double n = 0.01, f = 1e4;  // far/near 1e6
    EmbreeRenderer renderer({quad("wall", -7.0f, 100.0f)}, pool);
    protocol::ViewSpec v;
    v.width = 70;
    v.height = 50;
    v.projection = math::perspective(50, 70.0 / 50, n, f);
    Image<Rgba8> color(70, 50);
    Image<float> depth(70, 50);
    const auto stats = renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_EQ(stats.hits, 70u * 50);
    const double expected = test::gl_window_depth(7.0, n, f);
    for (std::size_t i = 0; i < depth.size(); ++i) ASSERT_NEAR(depth.data()[i], expected, 2e-7);
    // Facing the headlight: lit, opaque, and brightest in the middle (specular).
    EXPECT_EQ(color.at(35, 25).a, 255);
    EXPECT_GT(int(color.at(35, 25).r) + color.at(35, 25).g + color.at(35, 25).b, 150);
}

TEST(EmbreeRenderer, TiltedPlaneMatchesAnalyticRayCast) {
    ThreadPool pool(2);
    // The plane z = -5 + 0.5 x, as two big triangles.
    TriangleMesh tilted{"tilted", {{-50, -50, -30}, {50, -50, 20}, {50, 50, 20}, {-50, 50, -30}}, {{0, 1, 2}, {0, 2, 3}}};
    EmbreeRenderer renderer({tilted}, pool);
    protocol::ViewSpec v;
    v.width = v.height = 40;
    v.projection = math::perspective(60, 1, 0.1, 1000);
    Image<Rgba8> color(40, 40);
    Image<float> depth(40, 40);
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    const auto rays = ViewRays::create(v);
    for (int y = 0; y < 40; y += 3)
        for (int x = 0; x < 40; x += 3) {
            const Ray r = rays->ray(x + 0.5, y + 0.5);
            // origin + t·dir on z = -5 + 0.5 x
            const double t = (-5 + 0.5 * r.origin[0] - r.origin[2]) / (r.direction[2] - 0.5 * r.direction[0]);
            const auto d = rays->window_depth({r.origin[0] + t * r.direction[0], r.origin[1] + t * r.direction[1], r.origin[2] + t * r.direction[2]});
            ASSERT_TRUE(d);
            EXPECT_NEAR(depth.at(x, y), *d, 3e-6) << x << "," << y;
        }
}

TEST(EmbreeRenderer, BackgroundIsExactlyFarInBothConventions) {
    ThreadPool pool(2);
    EmbreeRenderer renderer({quad("small", -5.0f, 0.5f)}, pool);
    for (auto c : {protocol::DepthConvention::standard, protocol::DepthConvention::reversed}) {
        protocol::ViewSpec v;
        v.width = v.height = 64;
        v.depth_convention = c;
        v.depth_range = protocol::DepthRange::zero_to_one;
        v.projection = math::with_depth_mapping(math::perspective(60, 1, 0.1, 100), c == protocol::DepthConvention::reversed, true);
        Image<Rgba8> color(64, 64);
        Image<float> depth(64, 64);
        const std::array<float, 4> bg{0.2f, 0.4f, 0.6f, 1.0f};
        const auto stats = renderer.render(v, {}, bg, color.view(), depth.view());
        EXPECT_GT(stats.hits, 0u);
        EXPECT_LT(stats.hits, 64u * 64);
        const float far = c == protocol::DepthConvention::standard ? 1.0f : 0.0f;
        EXPECT_EQ(depth.at(0, 0), far);
        EXPECT_EQ(color.at(0, 0), (Rgba8{51, 102, 153, 255}));
        EXPECT_NE(depth.at(32, 32), far);
        const double surface = test::gl_window_depth(5.0, 0.1, 100);
        EXPECT_NEAR(depth.at(32, 32), c == protocol::DepthConvention::standard ? surface : 1.0 - surface, 1e-6);
    }
}

TEST(EmbreeRenderer, HiddenVariantsVanish) {
    ThreadPool pool(1);
    EmbreeRenderer renderer({quad("front", -3.0f, 10.0f), quad("back", -6.0f, 10.0f)}, pool);
    protocol::ViewSpec v;
    v.width = v.height = 8;
    v.projection = math::perspective(60, 1, 0.1, 100);
    Image<Rgba8> color(8, 8);
    Image<float> depth(8, 8);
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_NEAR(depth.at(4, 4), test::gl_window_depth(3, 0.1, 100), 1e-6);
    EXPECT_TRUE(renderer.set_visible("front", false));
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_NEAR(depth.at(4, 4), test::gl_window_depth(6, 0.1, 100), 1e-6);
    EXPECT_TRUE(renderer.set_visible("back", false));
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_EQ(depth.at(4, 4), 1.0f);
    EXPECT_FALSE(renderer.set_visible("nonexistent", false));
}

TEST(EmbreeRenderer, LightsFromTheLightsMessage) {
    ThreadPool pool(1);
    EmbreeRenderer renderer({quad("wall", -5.0f, 10.0f)}, pool);
    protocol::ViewSpec v;
    v.width = v.height = 8;
    v.projection = math::perspective(60, 1, 0.1, 100);
    Image<Rgba8> lit(8, 8), dark(8, 8);
    Image<float> depth(8, 8);
    protocol::Light red;
    red.enabled = true;
    red.position = {0, 0, 1, 0};
    red.diffuse = {1, 0, 0, 1};
    renderer.render(v, {red}, {0, 0, 0, 1}, lit.view(), depth.view());
    EXPECT_GT(lit.at(4, 4).r, 2 * lit.at(4, 4).g);
    protocol::Light off = red;
    off.enabled = false;
    renderer.render(v, {off}, {0, 0, 0, 1}, dark.view(), depth.view());
    EXPECT_EQ(dark.at(4, 4), (Rgba8{0, 0, 0, 255})) << "every light disabled: black, not the default headlight";
}

TEST(EmbreeRenderer, MovingPartsMoveWithoutTheRest) {
    ThreadPool pool(2);
    // Mesh 1 is a moving part; mesh 0 stays behind it.
    EmbreeRenderer renderer({quad("wall", -9.0f, 100.0f), quad("door", -4.0f, 100.0f)}, pool, {{1}});
    protocol::ViewSpec v;
    v.width = v.height = 16;
    v.projection = math::perspective(60, 1, 0.1, 100);
    Image<Rgba8> color(16, 16);
    Image<float> depth(16, 16);
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_NEAR(depth.at(8, 8), test::gl_window_depth(4, 0.1, 100), 1e-6);
    const Rgba8 facing = color.at(8, 8);
    renderer.set_part_transform(0, math::translation(0, 0, -2));  // the door moves back to z = -6
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_NEAR(depth.at(8, 8), test::gl_window_depth(6, 0.1, 100), 1e-6);
    // Turned by 180° about its centre it faces the viewer again: same lighting as before.
    renderer.set_part_transform(0, math::rotation_about({0, 0, -4}, {0, 1, 0}, 180));
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_NEAR(depth.at(8, 8), test::gl_window_depth(4, 0.1, 100), 1e-6);
    EXPECT_NEAR(color.at(8, 8).r, facing.r, 2);
    // Turned 60° about the vertical axis it is lit less (normals follow the part).
    renderer.set_part_transform(0, math::rotation_about({0, 0, -4}, {0, 1, 0}, 60));
    renderer.render(v, {}, {0, 0, 0, 1}, color.view(), depth.view());
    EXPECT_LT(color.at(8, 8).r + 10, facing.r);
    EXPECT_THROW(renderer.set_part_transform(1, math::identity()), std::out_of_range);
}
