#include "bench/bench_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace hrr::bench {

namespace {
// Perspective window depth (OpenGL, NDC z in [-1, 1] mapped to [0, 1]) of eye-space distance z > 0.
float window_depth(double z, double near, double far) {
    const double ndc = (far + near) / (far - near) - 2.0 * far * near / ((far - near) * z);
    return static_cast<float>(0.5 * ndc + 0.5);
}
}  // namespace

double eye_depth(float window_depth, protocol::DepthConvention convention, double near, double far) {
    const double d = std::clamp(double(window_depth), 0.0, 1.0);
    const double ndc = convention == protocol::DepthConvention::standard ? 2.0 * d - 1.0 : 1.0 - 2.0 * d;
    return 2.0 * far * near / ((far + near) - ndc * (far - near));
}

BenchInput sphere_input(int size) {
    // A unit sphere 3 units in front of a 60° camera, near 0.1, far 1000: like
    // the seeds' reference views, most of the depth range is crowded near 1.
    BenchInput in{"sphere", "unit sphere at distance 3 on background, perspective depth (near 0.1, far 1000)",
                  Image<Rgba8>(size, size, Rgba8{25, 25, 38, 255}), Image<float>(size, size, 1.0f)};
    const double near = 0.1, far = 1000.0, t = std::tan(M_PI / 6);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const double u = ((x + 0.5) / size * 2 - 1) * t, v = ((y + 0.5) / size * 2 - 1) * t;
            // Ray (u, v, -1) against the sphere |p - (0, 0, -3)| = 1.
            const double a = u * u + v * v + 1, b = -6.0, c = 8.0, disc = b * b - 4 * a * c;
            if (disc < 0) continue;
            const double s = (-b - std::sqrt(disc)) / (2 * a);
            in.depth.at(x, y) = window_depth(s, near, far);
            const double nx = u * s, ny = v * s, nz = -s + 3.0;  // normal = hit - centre
            const double lambert = std::max(0.0, (nx * 0.3 + ny * 0.5 + nz * 0.8) / std::sqrt(0.98));
            in.color.at(x, y) = Rgba8{std::uint8_t(40 + 200 * lambert), std::uint8_t(60 + 150 * lambert),
                                      std::uint8_t(90 + 100 * lambert), 255};
        }
    return in;
}

BenchInput staircase_input(int size) {
    BenchInput in{"staircase", "16 planes stepping through the depth range, a quarter background",
                  Image<Rgba8>(size, size), Image<float>(size, size)};
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const int step = x * 16 / size;
            const bool background = y < size / 4;
            in.depth.at(x, y) = background ? 1.0f : static_cast<float>(step + 0.5 * y / size) / 16.0f;
            in.color.at(x, y) = background ? Rgba8{0, 0, 0, 255}
                                           : Rgba8{std::uint8_t(step * 16), std::uint8_t(255 - step * 16), 128, 255};
        }
    return in;
}

BenchInput noise_input(int size) {
    BenchInput in{"noise", "uniform random depth and colour: the worst case for every codec",
                  Image<Rgba8>(size, size), Image<float>(size, size)};
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    for (std::size_t i = 0; i < in.depth.size(); ++i) {
        in.depth.data()[i] = d(rng);
        const auto r = rng();
        in.color.data()[i] = Rgba8{std::uint8_t(r), std::uint8_t(r >> 8), std::uint8_t(r >> 16), 255};
    }
    return in;
}

}  // namespace hrr::bench
