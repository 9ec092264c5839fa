// Ray-cast depth equals OpenGL's window depth for the same matrices: a plane
// at known distances, both conventions, both depth ranges, far/near up to 1e9
// and an infinite reversed projection.
#include <gtest/gtest.h>

#include <cmath>

#include "common/math/camera.hpp"
#include "tests/support/protocol_samples.hpp"
#include "remote/render/view_rays.hpp"

using namespace hrr;
using namespace hrr::remote;
using protocol::DepthConvention;
using protocol::DepthRange;

namespace {

// Reversed depth with NDC z in [0, 1]: near → 1, far → 0 (and f = ∞ allowed).
math::Mat4 reversed_perspective(double fovy, double aspect, double n, double f) {
    const double t = 1.0 / std::tan(fovy * M_PI / 360.0);
    math::Mat4 p{};
    math::at(p, 0, 0) = t / aspect;
    math::at(p, 1, 1) = t;
    math::at(p, 2, 2) = std::isinf(f) ? 0.0 : n / (f - n);
    math::at(p, 2, 3) = std::isinf(f) ? n : f * n / (f - n);
    math::at(p, 3, 2) = -1.0;
    return p;
}

// Where the pixel's ray meets the plane z = -distance (eye space; view = identity).
std::array<double, 3> hit_plane(const Ray& r, double distance) {
    const double t = (-distance - r.origin[2]) / r.direction[2];
    return {r.origin[0] + t * r.direction[0], r.origin[1] + t * r.direction[1], r.origin[2] + t * r.direction[2]};
}

}  // namespace

TEST(ViewRays, StandardDepthMatchesOpenGL) {
    for (auto range : {DepthRange::minus_one_to_one, DepthRange::zero_to_one})
        for (double ratio : {1e2, 1e6, 1e9}) {
            const double n = 0.01, f = n * ratio;
            protocol::ViewSpec v;
            v.width = 64;
            v.height = 48;
            v.depth_range = range;
            v.projection = math::with_depth_mapping(math::perspective(60, 64.0 / 48, n, f), false, range == DepthRange::zero_to_one);
            const auto rays = ViewRays::create(v);
            ASSERT_TRUE(rays);
            for (double distance : {n * 1.5, 1.0, f * 0.5}) {
                const auto p = hit_plane(rays->ray(10.5, 20.5), distance);
                const auto d = rays->window_depth(p);
                ASSERT_TRUE(d) << distance;
                EXPECT_NEAR(*d, test::gl_window_depth(distance, n, f), 1e-6) << "ratio " << ratio;
            }
            EXPECT_FALSE(rays->window_depth(hit_plane(rays->ray(1, 1), f * 2))) << "beyond far is clipped";
            EXPECT_FALSE(rays->window_depth(hit_plane(rays->ray(1, 1), n * 0.5))) << "before near is clipped";
        }
}

TEST(ViewRays, ReversedDepthIncludingAnInfiniteFarPlane) {
    for (double f : {1000.0, double(INFINITY)}) {
        const double n = 0.1;
        protocol::ViewSpec v;
        v.width = v.height = 32;
        v.depth_convention = DepthConvention::reversed;
        v.depth_range = DepthRange::zero_to_one;
        v.projection = reversed_perspective(90, 1, n, f);
        const auto rays = ViewRays::create(v);
        ASSERT_TRUE(rays);
        const Ray r = rays->ray(16, 16);
        EXPECT_NEAR(r.origin[2], -n, 1e-12) << "rays start on the near plane";
        EXPECT_EQ(std::isinf(r.t_far), std::isinf(f));
        for (double distance : {0.2, 10.0, 999.0}) {
            const auto d = rays->window_depth(hit_plane(r, distance));
            ASSERT_TRUE(d);
            const double expected = std::isinf(f) ? n / distance : (n / (f - n)) * (f / distance - 1.0);
            EXPECT_NEAR(*d, expected, 1e-6 * std::max(1.0, expected)) << distance;
        }
    }
}

TEST(ViewRays, ModelMatrixIsPartOfTheRay) {
    protocol::ViewSpec v;
    v.width = v.height = 16;
    v.projection = math::perspective(60, 1, 0.1, 100);
    v.model = math::translation(0, 0, -5);  // the object sits 5 in front; rays arrive in its own coordinates
    const auto rays = ViewRays::create(v);
    const Ray r = rays->ray(8, 8);
    EXPECT_NEAR(r.origin[2], 5 - 0.1, 1e-9);
    const double t = (0.0 - r.origin[2]) / r.direction[2];  // the model's z = 0 plane
    const auto d = rays->window_depth({r.origin[0] + t * r.direction[0], r.origin[1] + t * r.direction[1], 0.0});
    EXPECT_NEAR(*d, test::gl_window_depth(5.0, 0.1, 100), 1e-7);
}

TEST(ViewRays, SingularMatricesAreRefused) {
    protocol::ViewSpec v;
    v.width = v.height = 4;
    v.projection = math::Mat4{};
    EXPECT_FALSE(ViewRays::create(v));
}
