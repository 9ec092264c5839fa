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
};

BenchInput sphere_input(int size);
BenchInput staircase_input(int size);
BenchInput noise_input(int size);

}  // namespace hrr::bench
