#include "remote/scene/procedural_scene.hpp"

#include <cmath>

namespace hrr::remote {

namespace {

TriangleMesh tube(float radius, float z0, float z1, int segments) {
    TriangleMesh m{"casing", {}, {}};
    for (int i = 0; i < segments; ++i) {
        const float a = float(2 * M_PI * i / segments);
        m.vertices.push_back({radius * std::cos(a), radius * std::sin(a), z0});
        m.vertices.push_back({radius * std::cos(a), radius * std::sin(a), z1});
    }
    for (int i = 0; i < segments; ++i) {
        const auto a = std::uint32_t(2 * i), b = std::uint32_t(2 * ((i + 1) % segments));
        m.triangles.push_back({a, b, a + 1});
        m.triangles.push_back({b, b + 1, a + 1});
    }
    return m;
}

TriangleMesh sphere(const char* name, float radius, int rings, int segments) {
    TriangleMesh m{name, {}, {}};
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double theta = M_PI * r / rings, phi = 2 * M_PI * s / segments;
            m.vertices.push_back({float(radius * std::sin(theta) * std::cos(phi)), float(radius * std::sin(theta) * std::sin(phi)),
                                  float(radius * std::cos(theta))});
        }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const auto a = std::uint32_t(r * segments + s), b = std::uint32_t(r * segments + (s + 1) % segments);
            const auto c = a + std::uint32_t(segments), d = b + std::uint32_t(segments);
            m.triangles.push_back({a, c, b});
            m.triangles.push_back({b, c, d});
        }
    return m;
}

// Five twisted blades between hub and casing, as one mesh: one part that turns.
TriangleMesh blades(int count, float inner, float outer) {
    TriangleMesh m{"blades", {}, {}};
    const int steps = 12;
    for (int b = 0; b < count; ++b) {
        const double base = 2 * M_PI * b / count;
        const auto first = std::uint32_t(m.vertices.size());
        for (int i = 0; i <= steps; ++i) {
            const double r = inner + (outer - inner) * i / steps;
            const double twist = 0.6 - 0.4 * i / steps;  // pitch falls off towards the tip
            for (int side : {-1, 1}) {
                const double a = base + side * 0.18;
                m.vertices.push_back({float(r * std::cos(a)), float(r * std::sin(a)), float(side * 0.15 * std::sin(twist))});
            }
        }
        for (int i = 0; i < steps; ++i) {
            const std::uint32_t a = first + std::uint32_t(2 * i);
            m.triangles.push_back({a, a + 2, a + 1});
            m.triangles.push_back({a + 1, a + 2, a + 3});
        }
    }
    return m;
}

}  // namespace

std::vector<TriangleMesh> turbine_scene() {
    std::vector<TriangleMesh> scene;
    scene.push_back(tube(1.2f, -0.4f, 0.4f, 96));
    scene.push_back(sphere("hub", 0.25f, 24, 48));
    scene.push_back(blades(5, 0.22f, 1.15f));
    return scene;
}

}  // namespace hrr::remote
