#pragma once
// Test images for the benchmarks: synthetic scenes now (a sphere on
// background, a staircase, noise), rendered CFD geometry once a renderer is
// linked in. Every input is one 2.5D view: colour, window depth, convention.

#include <string>
#include <vector>

#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::bench {

struct BenchInput {
    std::string name;
    std::string description;
    Image<Rgba8> color;
    Image<float> depth;
    protocol::DepthConvention convention = protocol::DepthConvention::standard;
    double near = 0, far = 0;      // the projection's planes (0: synthetic depth without a camera)
    double background_share = 0;  // of the depth's pixels, where known
};

// Eye-space depth (distance along the view axis, > 0) of a window depth, by the
// inverse of OpenGL's mapping, in double: standard is NDC z ∈ [−1, 1] with
// d = z/2 + 1/2, reversed is NDC z ∈ [0, 1] with near → 1 (math::reversed_depth).
// Depths outside [0, 1] are clamped first, as a depth buffer would hold them.
double eye_depth(float window_depth, protocol::DepthConvention convention, double near, double far);

BenchInput sphere_input(int size);
BenchInput staircase_input(int size);
BenchInput noise_input(int size);

}  // namespace hrr::bench
