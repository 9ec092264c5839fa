#include "displaynode/reproject/local_layer.hpp"

#include <algorithm>
#include <cmath>

#include "common/math/vec3.hpp"
#include "common/mesh/mesh_loader.hpp"
#include "displaynode/reproject/triangle_raster.hpp"
#include "views/depth_convention.hpp"

namespace hrr::displaynode {

using namespace protocol;
using math::operator+;
using math::operator-;
using math::operator*;

namespace {

Rgba8 rgba_of(const math::Vec3& c) {
    auto channel = [](double v) { return std::uint8_t(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5); };
    return {channel(c[0]), channel(c[1]), channel(c[2]), 255};
}

math::Vec3 room_point(const math::Mat4& m, const math::Vec3& p) {
    const math::Vec4 r = math::transform(m, {p[0], p[1], p[2], 1.0});
    return {r[0] / r[3], r[1] / r[3], r[2] / r[3]};
}

// The planes a clip-space point must be on the inner side of: the near and far planes of the
// target's depth convention and range, and a guard band of twice the view each way.
constexpr double guard = 2.0;
std::array<double, 6> plane_distances(const math::Vec4& v, DepthConvention convention, DepthRange range) {
    const double x = v[0], y = v[1], z = v[2], w = v[3];
    const double low = z - views::lowest_ndc_z(range) * w;  // z/w at its lower end
    const double high = w - z;                                           // z/w at 1
    const double near = convention == DepthConvention::reversed ? high : low;
    const double far = convention == DepthConvention::reversed ? low : high;
    return {near, far, guard * w - x, guard * w + x, guard * w - y, guard * w + y};
}

// Sutherland–Hodgman against every plane: a triangle becomes a convex polygon of up to 9 corners. Most
// triangles are wholly inside (kept as they are) or wholly outside one plane (gone) and cost no more.
std::vector<math::Vec4> clip(std::vector<math::Vec4> polygon, DepthConvention convention, DepthRange range) {
    bool inside = true;
    std::array<int, 6> outside{};
    for (const math::Vec4& v : polygon) {
        const auto d = plane_distances(v, convention, range);
        for (std::size_t plane = 0; plane < 6; ++plane) {
            inside = inside && d[plane] >= 0;
            outside[plane] += !(d[plane] >= 0);
        }
    }
    if (inside) return polygon;
    if (std::find(outside.begin(), outside.end(), int(polygon.size())) != outside.end()) return {};
    for (std::size_t plane = 0; plane < 6 && !polygon.empty(); ++plane) {
        std::vector<math::Vec4> kept;
        for (std::size_t i = 0; i < polygon.size(); ++i) {
            const math::Vec4& a = polygon[i];
            const math::Vec4& b = polygon[(i + 1) % polygon.size()];
            const double da = plane_distances(a, convention, range)[plane], db = plane_distances(b, convention, range)[plane];
            if (da >= 0) kept.push_back(a);
            if ((da >= 0) != (db >= 0)) {
                const double t = da / (da - db);
                kept.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]), a[3] + t * (b[3] - a[3])});
            }
        }
        polygon = std::move(kept);
    }
    return polygon;
}

}  // namespace

LocalLayer LocalLayer::from_config(const config::ClusterConfig& config, std::vector<std::string>* errors) {
    std::vector<Part> parts;
    for (const config::LocalContent& content : config.local_content) {
        const Rgba8 color = rgba_of(content.color.value_or(math::Vec3{0.75, 0.75, 0.72}));
        std::vector<TriangleMesh> meshes;
        try {
            meshes = load_meshes(content.mesh);
        } catch (const std::exception& e) {
            if (errors) errors->push_back(content.mesh + ": " + e.what());  // the parsers name the mesh, not its file
            continue;
        }
        for (const TriangleMesh& mesh : meshes) {
            Part part{{}, mesh.triangles, color};
            part.vertices.reserve(mesh.vertices.size());
            for (const auto& v : mesh.vertices) part.vertices.push_back(room_point(content.to_room, {v[0], v[1], v[2]}));
            parts.push_back(std::move(part));
        }
    }
    return LocalLayer(std::move(parts), config.display.wand_ray);
}

std::size_t LocalLayer::triangle_count() const {
    std::size_t n = 0;
    for (const Part& p : parts_) n += p.triangles.size();
    return n;
}

std::vector<LocalLayer::Part> LocalLayer::wand_ray_parts(const math::Mat4& pointer_to_room) {
    // A box in the pointer's own frame (−z ahead of the tip), as its 8 corners and 12 triangles.
    auto box = [&](double half_x, double half_y, double z_near, double z_far, Rgba8 color) {
        Part p{{}, {{0, 1, 2}, {0, 2, 3}, {4, 6, 5}, {4, 7, 6}, {0, 4, 5}, {0, 5, 1}, {1, 5, 6}, {1, 6, 2}, {2, 6, 7}, {2, 7, 3}, {3, 7, 4}, {3, 4, 0}},
               color};
        for (const double z : {z_near, z_far})
            for (const auto& [x, y] : {std::pair{-half_x, -half_y}, std::pair{half_x, -half_y}, std::pair{half_x, half_y}, std::pair{-half_x, half_y}})
                p.vertices.push_back(room_point(pointer_to_room, {x, y, z}));
        return p;
    };
    constexpr double length = 1.5, beam = 0.003, marker = 0.009;
    return {box(beam, beam, 0.0, -length, Rgba8{255, 230, 90, 255}), box(marker, marker, -length + marker, -length - marker, Rgba8{255, 120, 40, 255})};
}

void LocalLayer::project(const Part& part, const ReprojectionTarget& target, const math::Mat4& pvm, const std::array<double, 3>& eye) {
    const ViewSpec& spec = target.spec;
    const double tw = target.color.width, th = target.color.height;
    for (const auto& t : part.triangles) {
        if (t[0] >= part.vertices.size() || t[1] >= part.vertices.size() || t[2] >= part.vertices.size()) continue;
        const math::Vec3 &a = part.vertices[t[0]], &b = part.vertices[t[1]], &c = part.vertices[t[2]];
        const auto finite = [](const math::Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); };
        if (!finite(a) || !finite(b) || !finite(c)) continue;  // a projective to_room can send a vertex to infinity
        // Lit from the eye, both faces: a surface facing the viewer is brightest.
        const math::Vec3 n = math::cross(b - a, c - a);
        const math::Vec3 to_eye = eye - (1.0 / 3.0) * (a + b + c);
        const double lengths = std::sqrt(math::dot(n, n) * math::dot(to_eye, to_eye));
        if (!(lengths > 0)) continue;  // degenerate, or the eye on it
        const double light = 0.35 + 0.65 * std::abs(math::dot(n, to_eye)) / lengths;
        if (!std::isfinite(light)) continue;
        const Rgba8 color{std::uint8_t(part.color.r * light), std::uint8_t(part.color.g * light), std::uint8_t(part.color.b * light), part.color.a};
        std::vector<math::Vec4> polygon;
        for (const math::Vec3* v : {&a, &b, &c}) polygon.push_back(math::transform(pvm, {(*v)[0], (*v)[1], (*v)[2], 1.0}));
        polygon = clip(std::move(polygon), spec.depth_convention, spec.depth_range);
        if (polygon.size() < 3) continue;
        std::vector<std::array<float, 3>> corners;  // x, y, window depth
        for (const math::Vec4& v : polygon) {
            const double ndc_z = v[2] / v[3];
            corners.push_back({float(views::window_x(v[0] / v[3], tw)), float(views::window_y(v[1] / v[3], th)),
                               float(views::window_depth(spec.depth_range, ndc_z))});
        }
        for (std::size_t i = 1; i + 1 < corners.size(); ++i) {  // a fan over the convex polygon
            Triangle p{{corners[0][0], corners[i][0], corners[i + 1][0]}, {corners[0][1], corners[i][1], corners[i + 1][1]},
                        {corners[0][2], corners[i][2], corners[i + 1][2]}, color, 0, 0};
            p.top = std::min({p.y[0], p.y[1], p.y[2]});
            p.bottom = std::max({p.y[0], p.y[1], p.y[2]});
            projected_.push_back(p);
        }
    }
}

const std::vector<LocalLayer::Triangle>& LocalLayer::project(const ReprojectionTarget& target, const std::optional<math::Mat4>& wand) {
    projected_.clear();
    const ViewSpec& spec = target.spec;
    const math::Mat4 pv = math::multiply(spec.projection, spec.view);  // the room is the local content's world
    const auto view_to_room = math::inverse(spec.view);
    if (empty(wand) || !math::all_finite(pv) || math::is_singular(pv) || !view_to_room) return projected_;
    const math::Vec4 eye4 = math::transform(*view_to_room, {0, 0, 0, 1});
    const std::array<double, 3> eye{eye4[0] / eye4[3], eye4[1] / eye4[3], eye4[2] / eye4[3]};
    for (const Part& part : parts_) project(part, target, pv, eye);
    if (wand_ray_ && wand && math::all_finite(*wand))
        for (const Part& part : wand_ray_parts(*wand)) project(part, target, pv, eye);
    return projected_;
}

void LocalLayer::draw(ReprojectionTarget& target, ThreadPool& pool, const std::optional<math::Mat4>& wand) {
    const std::vector<Triangle>& triangles = project(target, wand);
    if (triangles.empty()) return;
    const int th = target.color.height;
    const std::size_t bands = std::min<std::size_t>(std::max<std::size_t>(1, pool.parallelism()), std::size_t(std::max(1, th)));
    pool.parallel_for(bands, [&](std::size_t band) {
        const int y0 = int(band * std::size_t(th) / bands), y1 = int((band + 1) * std::size_t(th) / bands);
        for (const Triangle& p : triangles) {
            if (p.bottom < float(y0) - 1.0f || p.top > float(y1) + 1.0f) continue;
            rasterise({p.x[0], p.y[0], p.depth[0], p.color}, {p.x[1], p.y[1], p.depth[1], p.color}, {p.x[2], p.y[2], p.depth[2], p.color},
                      target, y0, y1);
        }
    });
}

}  // namespace hrr::displaynode
