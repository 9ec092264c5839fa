#include "remote/render/embree_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/frame_decoder.hpp"
#include "remote/render/view_rays.hpp"

namespace hrr::remote {

using protocol::Light;

namespace {

using Vec3 = std::array<double, 3>;
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 normalized(const Vec3& v) {
    const double n = std::sqrt(dot(v, v));
    return n > 0 ? Vec3{v[0] / n, v[1] / n, v[2] / n} : Vec3{0, 0, 1};
}

// Distinct, calm colours for the parts of a scene, by index.
std::array<float, 3> palette(std::size_t i) {
    const double hue = std::fmod(0.08 + 0.618034 * double(i), 1.0) * 6.0;
    const double s = 0.45, v = 0.85, c = v * s, x = c * (1 - std::abs(std::fmod(hue, 2.0) - 1)), m = v - c;
    const int sector = int(hue);
    const double r[6] = {c, x, 0, 0, x, c}, g[6] = {x, c, c, x, 0, 0}, b[6] = {0, 0, x, c, c, x};
    return {float(r[sector] + m), float(g[sector] + m), float(b[sector] + m)};
}


// Fixed-function Phong in eye space, two-sided, for one light.
Vec3 shade(const Light& l, const Vec3& p, const Vec3& n, const Vec3& to_eye, const std::array<float, 3>& kd) {
    Vec3 to_light;
    double attenuation = 1.0;
    if (l.position[3] == 0.0f) {
        to_light = normalized({l.position[0], l.position[1], l.position[2]});
    } else {
        const Vec3 d{l.position[0] / l.position[3] - p[0], l.position[1] / l.position[3] - p[1], l.position[2] / l.position[3] - p[2]};
        const double dist = std::sqrt(dot(d, d));
        to_light = normalized(d);
        attenuation = 1.0 / std::max(1e-9, l.attenuation[0] + l.attenuation[1] * dist + l.attenuation[2] * dist * dist);
        if (l.spot_cutoff != 180.0f) {
            const double cos_angle = -dot(to_light, normalized({l.spot_direction[0], l.spot_direction[1], l.spot_direction[2]}));
            if (cos_angle < std::cos(double(l.spot_cutoff) * M_PI / 180.0)) return {0, 0, 0};
            attenuation *= std::pow(std::max(0.0, cos_angle), double(l.spot_exponent));
        }
    }
    const double diffuse = std::max(0.0, dot(n, to_light));
    const Vec3 half = normalized({to_light[0] + to_eye[0], to_light[1] + to_eye[1], to_light[2] + to_eye[2]});
    double specular = diffuse > 0 ? std::max(0.0, dot(n, half)) : 0.0;
    for (int i = 0; i < 5; ++i) specular *= specular;  // shininess 32
    Vec3 out;
    for (int i = 0; i < 3; ++i)
        out[i] = attenuation * (l.ambient[i] * kd[i] * 0.5 + l.diffuse[i] * kd[i] * diffuse + l.specular[i] * 0.4 * specular);
    return out;
}

// A light given in room coordinates, moved into the eye space that `view` maps room space to.
Light in_eye_space(Light l, const math::Mat4& view) {
    const math::Vec4 p = math::transform(view, {l.position[0], l.position[1], l.position[2], l.position[3]});
    l.position = {float(p[0]), float(p[1]), float(p[2]), float(p[3])};
    const math::Vec4 d = math::transform(view, {l.spot_direction[0], l.spot_direction[1], l.spot_direction[2], 0.0});
    l.spot_direction = {float(d[0]), float(d[1]), float(d[2])};
    return l;
}

}  // namespace

EmbreeRenderer::EmbreeRenderer(std::vector<TriangleMesh> meshes, ThreadPool& pool, std::vector<std::vector<std::size_t>> moving_parts)
    : pool_(pool), meshes_(std::move(meshes)) {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("Embree: cannot create a device");
    top_ = rtcNewScene(device_);
    layer_of_.assign(meshes_.size(), 0);
    for (std::size_t part = 0; part < moving_parts.size(); ++part)
        for (std::size_t mesh : moving_parts[part]) {
            if (mesh >= meshes_.size()) throw std::out_of_range("moving part names mesh " + std::to_string(mesh));
            layer_of_[mesh] = part + 1;
        }
    layers_.resize(moving_parts.size() + 1);
    for (Layer& layer : layers_) {
        layer.scene = rtcNewScene(device_);
        rtcSetSceneBuildQuality(layer.scene, RTC_BUILD_QUALITY_HIGH);
    }
    geometries_.resize(meshes_.size());
    for (std::size_t i = 0; i < meshes_.size(); ++i) {
        const auto& mesh = meshes_[i];
        RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                     3 * sizeof(float), mesh.vertices.size()));
        for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
            for (int k = 0; k < 3; ++k) vertices[3 * v + std::size_t(k)] = mesh.vertices[v][std::size_t(k)];
        auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                       3 * sizeof(unsigned), mesh.triangles.size()));
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
            for (int k = 0; k < 3; ++k) {
                if (mesh.triangles[t][std::size_t(k)] >= mesh.vertices.size())
                    throw std::runtime_error("mesh '" + mesh.name + "' has a vertex index out of range");
                indices[3 * t + std::size_t(k)] = mesh.triangles[t][std::size_t(k)];
            }
        rtcCommitGeometry(g);
        Layer& layer = layers_[layer_of_[i]];
        rtcAttachGeometryByID(layer.scene, g, static_cast<unsigned>(layer.meshes.size()));
        layer.meshes.push_back(i);
        geometries_[i] = g;
        visible_.push_back(true);
        // By name, not index: every MPI rank holding a share of the scene colours a part alike.
        mesh_colors_.push_back(palette(std::hash<std::string>{}(mesh.name) % 4096));
        for (const auto& v : mesh.vertices) bounds_.extend(v);
    }
    for (std::size_t l = 0; l < layers_.size(); ++l) {
        Layer& layer = layers_[l];
        rtcCommitScene(layer.scene);
        layer.dirty = false;
        layer.instance = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(layer.instance, layer.scene);
        const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        rtcSetGeometryTransform(layer.instance, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, identity);
        rtcCommitGeometry(layer.instance);
        rtcAttachGeometryByID(top_, layer.instance, static_cast<unsigned>(l));
    }
}

EmbreeRenderer::~EmbreeRenderer() {
    for (RTCGeometry g : geometries_) rtcReleaseGeometry(g);
    for (Layer& layer : layers_) {
        if (layer.instance) rtcReleaseGeometry(layer.instance);
        if (layer.scene) rtcReleaseScene(layer.scene);
    }
    if (top_) rtcReleaseScene(top_);
    if (device_) rtcReleaseDevice(device_);
}

bool EmbreeRenderer::set_visible(const std::string& name, bool visible) {
    bool found = false;
    for (std::size_t i = 0; i < meshes_.size(); ++i)
        if (meshes_[i].name == name) {
            found = true;
            if (visible_[i] != visible) {
                visible_[i] = visible;
                visible ? rtcEnableGeometry(geometries_[i]) : rtcDisableGeometry(geometries_[i]);
                layers_[layer_of_[i]].dirty = true;
            }
        }
    return found;
}

void EmbreeRenderer::set_part_transform(std::size_t part, const math::Mat4& m) {
    if (part + 1 >= layers_.size()) throw std::out_of_range("no moving part " + std::to_string(part));
    const auto inverse = math::inverse(m);
    if (!inverse) throw std::invalid_argument("a moving part's transform must be invertible");
    Layer& layer = layers_[part + 1];
    float columns[16];
    for (int i = 0; i < 16; ++i) columns[i] = float(m[std::size_t(i)]);
    rtcSetGeometryTransform(layer.instance, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, columns);
    rtcCommitGeometry(layer.instance);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) math::at(layer.normal_matrix, r, c) = math::at(*inverse, c, r);
    top_dirty_ = true;
}

void EmbreeRenderer::commit_if_changed() {
    for (Layer& layer : layers_)
        if (layer.dirty) {
            rtcCommitScene(layer.scene);
            rtcCommitGeometry(layer.instance);
            layer.dirty = false;
            top_dirty_ = true;
        }
    if (top_dirty_) {
        rtcCommitScene(top_);
        top_dirty_ = false;
    }
}

// What a view's pixels are shaded with: its rays, its eye space, its lights (in eye space), the clip plane.
struct ViewShading {
    const ViewRays& rays;
    const std::array<double, 4>& clip_plane;
    const math::Mat4& model_view;
    const math::Mat4& model_view_inverse;  // its transpose takes normals to eye space
    const std::vector<Light>& lights;
    float far;
    Rgba8 background;
};

// A ray's nearest surface: where along the ray, which mesh, its normal in model space.
struct SurfaceHit {
    double t;
    std::size_t mesh;
    Vec3 normal;
};

namespace {

// One pixel from its ray and what the ray hit (nothing: background). True when it shows a surface.
bool shade_pixel(const ViewShading& v, const Ray& ray, const std::optional<SurfaceHit>& hit, const std::vector<std::array<float, 3>>& mesh_colors,
                 Rgba8& color, float& depth) {
    std::optional<float> d;
    Vec3 p{};
    if (hit) {
        p = {ray.origin[0] + hit->t * ray.direction[0], ray.origin[1] + hit->t * ray.direction[1], ray.origin[2] + hit->t * ray.direction[2]};
        d = v.rays.window_depth(p);
    }
    if (!d) {
        depth = v.far;
        color = v.background;
        return false;
    }
    // A surface exactly at the far value would read as background: keep it one step nearer.
    depth = *d == v.far ? std::nextafter(v.far, 0.5f) : *d;
    const math::Vec4 pe = math::transform(v.model_view, {p[0], p[1], p[2], 1.0});
    const Vec3 eye_point{pe[0] / pe[3], pe[1] / pe[3], pe[2] / pe[3]};
    const Vec3& ng = hit->normal;
    Vec3 n;
    for (int i = 0; i < 3; ++i)
        n[i] = math::at(v.model_view_inverse, 0, i) * ng[0] + math::at(v.model_view_inverse, 1, i) * ng[1] + math::at(v.model_view_inverse, 2, i) * ng[2];
    n = normalized(n);
    const Vec3 to_eye = normalized({-eye_point[0], -eye_point[1], -eye_point[2]});
    if (dot(n, to_eye) < 0) n = {-n[0], -n[1], -n[2]};
    Vec3 rgb{0, 0, 0};
    for (const Light& l : v.lights) {
        const Vec3 c = shade(l, eye_point, n, to_eye, mesh_colors[hit->mesh]);
        for (int i = 0; i < 3; ++i) rgb[i] += c[i];
    }
    auto channel = [](double x) { return std::uint8_t(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
    color = Rgba8{channel(rgb[0]), channel(rgb[1]), channel(rgb[2]), 255};
    return true;
}

// The primary rays of a 4×4 block of pixels at (bx, by) into an Embree packet; pixels at or beyond
// (x1, y1) are left out (`inside` false), and so is a ray the clip plane leaves nothing of
// (`valid` 0 while `inside`: it shows background).
// The part of a ray's interval [t_near, t_far] on the kept side of `plane` (a·x + b·y + c·z + d <= 0);
// t_near > t_far when nothing is left.
void clip_interval(const std::array<double, 4>& plane, const Ray& ray, double& t_near, double& t_far) {
    if (plane[0] == 0.0 && plane[1] == 0.0 && plane[2] == 0.0) return;
    const double at_origin = plane[0] * ray.origin[0] + plane[1] * ray.origin[1] + plane[2] * ray.origin[2] + plane[3];
    const double rate = plane[0] * ray.direction[0] + plane[1] * ray.direction[1] + plane[2] * ray.direction[2];
    if (rate == 0.0) {
        if (at_origin > 0.0) t_near = std::numeric_limits<double>::infinity();
        return;
    }
    const double crossing = -at_origin / rate;
    if (rate > 0.0) t_far = std::min(t_far, crossing);  // the ray leaves the kept side
    else t_near = std::max(t_near, crossing);           // the ray enters it
}

void fill_packet(const ViewShading& view, int bx, int by, int x1, int y1, RTCRayHit16& packet, int (&valid)[16], bool (&inside)[16],
                 Ray (&block_rays)[16]) {
    const ViewRays& rays = view.rays;
    for (int i = 0; i < 16; ++i) {
        const int x = bx + i % 4, y = by + i / 4;
        inside[i] = x < x1 && y < y1;
        const Ray ray = inside[i] ? rays.ray(x + 0.5, y + 0.5) : Ray{{0, 0, 0}, {0, 0, 1}, 0};
        double t_near = 0.0, t_far = ray.t_far;
        clip_interval(view.clip_plane, ray, t_near, t_far);
        const bool left = t_near <= t_far;
        valid[i] = inside[i] && left ? -1 : 0;
        if (!left) t_near = t_far = 0.0;
        block_rays[i] = ray;
        packet.ray.org_x[i] = float(ray.origin[0]);
        packet.ray.org_y[i] = float(ray.origin[1]);
        packet.ray.org_z[i] = float(ray.origin[2]);
        packet.ray.dir_x[i] = float(ray.direction[0]);
        packet.ray.dir_y[i] = float(ray.direction[1]);
        packet.ray.dir_z[i] = float(ray.direction[2]);
        packet.ray.tnear[i] = float(t_near);
        packet.ray.tfar[i] = std::isinf(t_far) ? INFINITY : float(t_far);
        packet.ray.mask[i] = 0xFFFFFFFFu;
        packet.ray.time[i] = 0.0f;
        packet.ray.flags[i] = 0;
        packet.ray.id[i] = unsigned(i);
        packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
}

}  // namespace

std::optional<SurfaceHit> EmbreeRenderer::hit_of(const RTCRayHit16& packet, int i) const {
    if (packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    // Hits in an instance report the normal in the instance's own space.
    const Layer& layer = layers_[packet.hit.instID[0][i]];
    const Vec3 local{packet.hit.Ng_x[i], packet.hit.Ng_y[i], packet.hit.Ng_z[i]};
    Vec3 ng;
    for (int k = 0; k < 3; ++k)
        ng[std::size_t(k)] = math::at(layer.normal_matrix, k, 0) * local[0] + math::at(layer.normal_matrix, k, 1) * local[1] +
                             math::at(layer.normal_matrix, k, 2) * local[2];
    return SurfaceHit{packet.ray.tfar[i], layer.meshes[packet.hit.geomID[i]], ng};
}

// Coherent primary rays in packets of 4×4 pixels: Embree traces them together.
std::uint64_t EmbreeRenderer::render_tile(const ViewShading& view, int x0, int y0, int x1, int y1, ImageView<Rgba8> color, ImageView<float> depth) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    std::uint64_t hits = 0;
    for (int by = y0; by < y1; by += 4)
        for (int bx = x0; bx < x1; bx += 4) {
            alignas(64) int valid[16];
            alignas(64) RTCRayHit16 packet;
            bool inside[16];
            Ray block_rays[16];
            fill_packet(view, bx, by, x1, y1, packet, valid, inside, block_rays);
            rtcIntersect16(valid, top_, &context, &packet);
            for (int i = 0; i < 16; ++i) {
                if (!inside[i]) continue;
                const int x = bx + i % 4, y = by + i / 4;
                const auto hit = valid[i] ? hit_of(packet, i) : std::nullopt;
                hits += shade_pixel(view, block_rays[i], hit, mesh_colors_, color.at(x, y), depth.at(x, y));
            }
        }
    return hits;
}

RenderStats EmbreeRenderer::render(const protocol::ViewSpec& view, const std::vector<Light>& requested_lights,
                                   const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) {
    const auto start = std::chrono::steady_clock::now();
    commit_if_changed();
    const auto rays = ViewRays::create(view);
    if (!rays) throw std::invalid_argument("view " + std::to_string(view.view_id) + " has a singular projection*view*model");
    // PROTOCOL.md LIGHTS: given in room coordinates, shaded in this view's eye space, so every
    // view of a request (every wall, every cube face) sees the same light in the same place.
    std::vector<Light> lights;
    const auto& head = view.head;
    if (requested_lights.empty()) lights.push_back(protocol::point_light_at({head[12], head[13], head[14]}));  // its translation
    for (const Light& l : requested_lights)
        if (l.enabled) lights.push_back(l);
    for (Light& l : lights) l = in_eye_space(l, view.view);
    // Normals go to eye space with the inverse transpose of the model-view matrix.
    const auto mv_inverse = math::inverse(rays->model_view());
    if (!mv_inverse) throw std::invalid_argument("view " + std::to_string(view.view_id) + " has a singular model-view matrix");
    const ViewShading shading{*rays, clip_plane_, rays->model_view(), *mv_inverse, lights, protocol::codec::far_depth(view.depth_convention),
                              protocol::codec::to_rgba8(background)};
    constexpr int tile = 64;
    const int tiles_x = (view.width + tile - 1) / tile, tiles_y = (view.height + tile - 1) / tile;
    std::vector<std::uint64_t> hits_per_tile(std::size_t(tiles_x) * tiles_y, 0);
    pool_.parallel_for(hits_per_tile.size(), [&](std::size_t index) {
        const int x0 = int(index % tiles_x) * tile, y0 = int(index / tiles_x) * tile;
        hits_per_tile[index] = render_tile(shading, x0, y0, std::min<int>(x0 + tile, view.width), std::min<int>(y0 + tile, view.height), color, depth);
    });
    RenderStats stats;
    stats.rays = std::uint64_t(view.width) * view.height;
    for (auto h : hits_per_tile) stats.hits += h;
    stats.render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

}  // namespace hrr::remote
