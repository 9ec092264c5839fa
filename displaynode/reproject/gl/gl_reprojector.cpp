#include "displaynode/reproject/gl/gl_reprojector.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "common/math/mat4.hpp"
#include "displaynode/reproject/gl/gl_program.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "views/depth_convention.hpp"

namespace hrr::displaynode::gl {

using namespace protocol;

namespace {

// What every vertex shader begins with: the source's textures and the projection, and each source pixel's
// classification as reprojection.cpp's project_row makes it, in double precision: kind 0 no point
// (background, behind the eye, beyond the depth range, or for meshes beyond half a target around it), 1 a
// point inside the target, 2 a mesh corner outside it; its window position, depth and eye distance.
constexpr const char* prelude = R"(#version 450 core
uniform sampler2DArray source_depth;  // R32F, the sources' window depths, rows top first, a layer a view
uniform sampler2DArray source_color;  // RGBA8
uniform int layer;                    // this view's
uniform dmat4 to_clip;           // source NDC -> target clip, y flipped: the window's y is the target's row
uniform dvec4 back_w;            // the source's inverse projection's last row: the scene point's homogeneous scale
uniform ivec2 source_size;
uniform ivec2 target_size;
uniform float far_depth;         // the source's background
uniform double z_scale, z_offset;  // the source's window depth -> NDC z
uniform bool target_full_range;    // the target's window depth is (z/w + 1)/2, not z/w
uniform bool mesh;                 // corners outside the target count (kind 2)
uniform bool holes;                // mesh-holes
uniform float edge_ratio;          // mesh_edge_ratio

struct Corner {
    int kind;
    dvec2 window;  // target pixels
    float x, y;    // the same, as stored
    float depth;   // window depth
    float eye;     // distance from the target's eye along its axis (meshes)
};

vec4 source_rgba(ivec2 p) { return texelFetch(source_color, ivec3(p, layer), 0); }

Corner corner_of(ivec2 p) {
    Corner c = Corner(0, dvec2(0.0lf), 0.0, 0.0, 0.0, 0.0);
    float d = texelFetch(source_depth, ivec3(p, layer), 0).r;
    if (d == far_depth || isnan(d)) return c;
    dvec4 ndc = dvec4((2.0lf * p.x + 1.0lf) / source_size.x - 1.0lf, 1.0lf - (2.0lf * p.y + 1.0lf) / source_size.y,
                      z_scale * double(d) + z_offset, 1.0lf);
    dvec4 clip = to_clip * ndc;
    if (!(clip.w > 0.0lf)) return c;
    double z = clip.z / clip.w;
    if (target_full_range) z = 0.5lf * (z + 1.0lf);
    if (!(z >= 0.0lf && z <= 1.0lf)) return c;
    dvec2 size = dvec2(target_size);
    c.window = 0.5lf * size * (clip.xy / clip.w + 1.0lf);
    c.x = float(c.window.x);
    c.y = float(c.window.y);
    c.depth = float(z);
    c.eye = float(abs(clip.w / dot(back_w, ndc)));
    // Judged as stored, in float, as on the CPU; mesh corners within half a target around it.
    if (c.x >= 0.0 && c.x < float(target_size.x) && c.y >= 0.0 && c.y < float(target_size.y)) c.kind = 1;
    else if (mesh && all(greaterThanEqual(c.window, -0.5lf * size)) && all(lessThan(c.window, 1.5lf * size))) c.kind = 2;
    return c;
}

// Of a triangle whose corners are all points: whether mesh-holes leaves it out as spanning a depth edge,
// its corners' eye distances more than edge_ratio apart (NaN too), as draw_mesh's `triangle` judges it.
bool spans_edge(Corner a, Corner b, Corner c) {
    float lo = min(a.eye, min(b.eye, c.eye)), hi = max(a.eye, max(b.eye, c.eye));
    return holes && !(hi - lo <= edge_ratio * lo);
}

void nothing() {
    gl_PointSize = 1.0;
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside: clipped
}
)";

// What the point shaders add: their outputs, this vertex's point, and its sprite.
constexpr const char* point_prelude = R"(
flat out vec4 color;
flat out ivec4 box;  // pixels [x, z) x [y, w)

// This vertex's source pixel p and its corner, its colour set; false, and the vertex clipped, where it is
// no point inside the target.
bool own_point(out ivec2 p, out Corner c) {
    p = ivec2(gl_VertexID % source_size.x, gl_VertexID / source_size.x);
    color = source_rgba(p);
    box = ivec4(0);
    c = corner_of(p);
    if (c.kind == 1) return true;
    nothing();
    return false;
}

// A point sprite over the pixels [b.xy, b.zw), at a depth.
void sprite(ivec4 b, float depth) {
    box = b;
    vec2 size = vec2(b.zw - b.xy);
    vec2 centre = vec2(b.xy) + 0.5 * size;
    gl_PointSize = max(size.x, size.y);
    gl_Position = vec4(2.0 * centre / vec2(target_size) - 1.0, depth, 1.0);
}
)";

// Every source pixel a point: its splat box as reprojection.cpp's extents and splat_code find it, drawn as a
// point sprite over its box (the fragment shader keeps the box's pixels only), at the point's window depth.
constexpr const char* points_vertex = R"(
uniform bool adaptive;

void reach(inout ivec4 edges, ivec2 own, ivec2 p) {  // edges: left, top, right, bottom
    Corner c = corner_of(p);
    ivec2 q = ivec2(c.x, c.y);
    bool near = c.kind == 1 && all(lessThanEqual(abs(q - own), ivec2(3)));
    if (!near) q = own;
    edges.xy = min(edges.xy, q + 1);
    edges.zw = max(edges.zw, q);
}

void main() {
    ivec2 p;
    Corner c;
    if (!own_point(p, c)) return;
    ivec2 own = ivec2(c.x, c.y);
    ivec4 edges = ivec4(own, own + 1);
    if (adaptive) {
        bool right = p.x + 1 < source_size.x, below = p.y + 1 < source_size.y;
        if (right) reach(edges, own, p + ivec2(1, 0));
        if (below) reach(edges, own, p + ivec2(0, 1));
        if (right && below) reach(edges, own, p + ivec2(1, 1));
        edges.xy = max(edges.xy, own - 2);
        edges.zw = min(edges.zw, edges.xy + 3);
    }
    sprite(edges, c.depth);
}
)";

constexpr const char* box_fragment = R"(#version 450 core
flat in vec4 color;
flat in ivec4 box;
out vec4 fragment;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    if (p.x < box.x || p.y < box.y || p.x >= box.z || p.y >= box.w) discard;
    fragment = color;
}
)";

// Meshes: six vertices a 2×2 block of source pixels, its triangles (tl, tr, bl) and (tr, br, bl), each
// drawn when its three corners are points and, with holes, their eye distances are within edge_ratio of
// each other, as reprojection.cpp's draw_mesh decides it; a triangle not drawn is moved outside, whole.
// Depth and colour interpolated linearly in the window (w is 1), as the CPU's rasteriser does.
constexpr const char* mesh_vertex = R"(
out vec4 color;

bool drawn(Corner a, Corner b, Corner c) { return a.kind != 0 && b.kind != 0 && c.kind != 0 && !spans_edge(a, b, c); }

void main() {
    int block = gl_VertexID / 6, k = gl_VertexID % 6;
    ivec2 tl = ivec2(block % (source_size.x - 1), block / (source_size.x - 1));
    ivec2 corners[6] = ivec2[6](tl, tl + ivec2(1, 0), tl + ivec2(0, 1), tl + ivec2(1, 0), tl + ivec2(1, 1), tl + ivec2(0, 1));
    int first = k < 3 ? 0 : 3;
    Corner a = corner_of(corners[first]), b = corner_of(corners[first + 1]), c = corner_of(corners[first + 2]);
    color = source_rgba(corners[k]);
    if (!drawn(a, b, c)) {
        nothing();
        return;
    }
    Corner mine = k == first ? a : (k == first + 1 ? b : c);
    gl_Position = vec4(2.0 * vec2(mine.x, mine.y) / vec2(target_size) - 1.0, mine.depth, 1.0);
}
)";

constexpr const char* mesh_fragment = R"(#version 450 core
in vec4 color;
out vec4 fragment;
void main() { fragment = color; }
)";

// Meshes: a point for each source pixel inside the target that is a corner of a block with a triangle cut
// (not drawn, but with a corner that is a point), so that parts one pixel thin still show, as on the CPU.
constexpr const char* cut_points_vertex = R"(
bool cut(Corner a, Corner b, Corner c) {
    if (a.kind == 0 || b.kind == 0 || c.kind == 0) return a.kind != 0 || b.kind != 0 || c.kind != 0;
    return spans_edge(a, b, c);
}

void main() {
    ivec2 p;
    Corner own;
    if (!own_point(p, own)) return;
    // The blocks p is a corner of: those whose top-left is p, p - (1, 0), p - (0, 1), p - (1, 1).
    Corner n[9];  // the 3×3 around p, row by row
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            ivec2 q = p + ivec2(i - 1, j - 1);
            bool inside = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, source_size));
            n[j * 3 + i] = inside ? corner_of(q) : Corner(0, dvec2(0.0lf), 0.0, 0.0, 0.0, 0.0);
        }
    bool any_cut = false;
    for (int by = 0; by < 2; ++by)
        for (int bx = 0; bx < 2; ++bx) {
            ivec2 block = p - ivec2(1 - bx, 1 - by);
            if (any(lessThan(block, ivec2(0))) || block.x + 1 >= source_size.x || block.y + 1 >= source_size.y) continue;
            int t = by * 3 + bx;  // the block's top-left in n
            Corner tl = n[t], tr = n[t + 1], bl = n[t + 3], br = n[t + 4];
            any_cut = any_cut || cut(tl, tr, bl) || cut(tr, br, bl);
        }
    if (!any_cut) {
        nothing();
        return;
    }
    ivec2 pixel = ivec2(own.x, own.y);
    sprite(ivec4(pixel, pixel + 1), own.depth);
}
)";

// `asis`: each target pixel the source pixel nearest its centre, in integers as screen_drawing.cpp's
// nearest_rows finds it, the background where the source has no surface. A triangle over the whole target.
constexpr const char* over_target_vertex = R"(#version 450 core
void main() { gl_Position = vec4(vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0, 0.0, 1.0); }
)";

constexpr const char* asis_fragment = R"(#version 450 core
uniform sampler2DArray source_depth;
uniform sampler2DArray source_color;
uniform int layer;
uniform ivec2 source_size;
uniform ivec2 target_size;
uniform float far_depth;
uniform vec4 background;
out vec4 fragment;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);  // rows top first, as the target reads back
    ivec2 s = ((2 * p + 1) * source_size) / (2 * target_size);
    float d = texelFetch(source_depth, ivec3(s, layer), 0).r;
    fragment = d == far_depth || isnan(d) ? background : texelFetch(source_color, ivec3(s, layer), 0);
}
)";

// The local layer's triangles, as LocalLayer::project placed them: corners in target pixels and window depth.
constexpr const char* triangles_vertex = R"(#version 450 core
layout(location = 0) in vec3 corner;  // x, y (rows top first), window depth
layout(location = 1) in vec4 corner_color;
uniform ivec2 target_size;
out vec4 color;
void main() {
    color = corner_color;
    gl_Position = vec4(2.0 * corner.xy / vec2(target_size) - 1.0, corner.z, 1.0);
}
)";

math::Mat4 pvm_of(const ViewSpec& s) { return math::multiply(s.projection, math::multiply(s.view, s.model)); }

static_assert(6ull * (max_view_extent - 1) * (max_view_extent - 1) <= 0x7fffffffull, "a mesh's vertex count fits GLsizei");

struct LocalVertex {
    float x, y, depth;
    Rgba8 color;
};
static_assert(sizeof(LocalVertex) == 16);

}  // namespace

struct GlReprojector::Resources {
    GlProgram points{"GL reprojection (points, adaptive)", std::string(prelude) + point_prelude + points_vertex, box_fragment};
    GlProgram mesh{"GL reprojection (mesh triangles)", std::string(prelude) + mesh_vertex, mesh_fragment};
    GlProgram cut_points{"GL reprojection (mesh cut points)", std::string(prelude) + point_prelude + cut_points_vertex, box_fragment};
    GlProgram local{"GL local layer", triangles_vertex, mesh_fragment};
    GlProgram asis{"GL asis", over_target_vertex, asis_fragment};
    GLuint vertex_array = 0, framebuffer = 0, color_buffer = 0, depth_buffer = 0;
    GLuint local_array = 0, local_vertices = 0;
    int width = 0, height = 0;
    std::vector<LocalVertex> local_corners;
    // The layers of upload(), drawn by draw(layer, splat): for one context alone (tests, benchmarks).
    GlViewLayers own_layers;
    StagingRing own_staging;

    int max_target = 0;  // the driver's limit

    Resources() {
        GLint renderbuffer = 0, viewport[2] = {0, 0};
        GLfloat point_sizes[2] = {0, 0};
        glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &renderbuffer);
        glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
        glGetFloatv(GL_POINT_SIZE_RANGE, point_sizes);
        max_target = std::min({renderbuffer, viewport[0], viewport[1], int(max_view_extent)});
        if (point_sizes[1] < 3.0f)
            throw std::runtime_error("GL reprojection: this driver's points are at most " + std::to_string(point_sizes[1]) +
                                     " pixels; adaptive splats need 3");
        glGenVertexArrays(1, &vertex_array);
        glGenFramebuffers(1, &framebuffer);
        glGenRenderbuffers(1, &color_buffer);
        glGenRenderbuffers(1, &depth_buffer);
        glGenVertexArrays(1, &local_array);
        glGenBuffers(1, &local_vertices);
        glBindVertexArray(local_array);
        glBindBuffer(GL_ARRAY_BUFFER, local_vertices);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LocalVertex), reinterpret_cast<const void*>(offsetof(LocalVertex, x)));
        glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(LocalVertex), reinterpret_cast<const void*>(offsetof(LocalVertex, color)));
        glEnableVertexAttribArray(0);
        glEnableVertexAttribArray(1);
        glBindVertexArray(0);
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        check_gl("making the reprojection's objects");
    }
    ~Resources() {
        glDeleteBuffers(1, &local_vertices);
        glDeleteVertexArrays(1, &local_array);
        glDeleteRenderbuffers(1, &depth_buffer);
        glDeleteRenderbuffers(1, &color_buffer);
        glDeleteFramebuffers(1, &framebuffer);
        glDeleteVertexArrays(1, &vertex_array);
    }

    void size_target(int w, int h) {
        if (w == width && h == height) return;
        glBindRenderbuffer(GL_RENDERBUFFER, color_buffer);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
        width = height = 0;  // until the storage is there
        check_gl("the target's storage");
        glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_buffer);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_buffer);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw std::runtime_error("GL reprojection: the target's framebuffer (RGBA8, 32-bit float depth) is not complete");
        width = w;
        height = h;
    }

};

GlReprojector::GlReprojector() : gl_(std::make_unique<Resources>()) {}
GlReprojector::~GlReprojector() = default;

bool GlReprojector::begin(const ViewSpec& target, Rgba8 background) {
    if (target.width == 0 || target.height == 0 || target.width > gl_->max_target || target.height > gl_->max_target) return false;
    target_ = target;
    gl_->size_target(target.width, target.height);
    glBindFramebuffer(GL_FRAMEBUFFER, gl_->framebuffer);
    glViewport(0, 0, target.width, target.height);
    glClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, background.a / 255.0f);
    glClearDepth(codec::far_depth(target.depth_convention));
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    return true;
}

void GlReprojector::upload(std::span<const LayerUpload> uploads, ThreadPool* pool) { gl_->own_layers.upload(uploads, gl_->own_staging, pool); }

void GlReprojector::upload(std::span<const DecodedView* const> views, ThreadPool* pool) {
    std::vector<LayerUpload> uploads;
    for (std::size_t i = 0; i < views.size(); ++i) uploads.push_back({i, views[i]});
    forget(views.size());
    upload(uploads, pool);
}

bool GlReprojector::holds(std::size_t layer) const { return gl_->own_layers.holds(layer); }

void GlReprojector::forget(std::size_t layers_to_come) { gl_->own_layers.forget(layers_to_come); }

bool GlReprojector::draw(std::size_t layer, Splat splat) { return draw(gl_->own_layers, layer, splat); }

bool GlReprojector::draw_asis(std::size_t layer, Rgba8 background) { return draw_asis(gl_->own_layers, layer, background); }

bool GlReprojector::draw(const DecodedView& source, Splat splat) {
    const DecodedView* one[] = {&source};
    upload(one, nullptr);
    return draw(0, splat);
}

namespace {

// The state every draw into the target shares: its framebuffer, the depth test in its convention, and
// window depth as the target stores it, in 0..1 (clip control: z/w, not (z/w + 1)/2).
void target_state(GLuint framebuffer, DepthConvention convention) {
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(convention == DepthConvention::standard ? GL_LESS : GL_GREATER);
    glDisable(GL_DITHER);  // colours as interpolated, on any hardware
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
}

}  // namespace

bool GlReprojector::draw(const GlViewLayers& layers, std::size_t layer, Splat splat) {
    const GlViewLayers::Layer* drawable = layers.drawable(layer);
    if (!drawable) return false;
    const GlViewLayers::Layer& source = *drawable;
    const ViewSpec& s = source.spec;
    const auto source_pvm = pvm_of(s);
    const auto target_pvm = pvm_of(target_);
    if (!math::all_finite(source_pvm) || !math::all_finite(target_pvm) || math::is_singular(target_pvm)) return false;
    const auto back = math::inverse(source_pvm);
    if (!back) return false;
    const int sw = source.width, sh = source.height;
    if (source.empty || gl_->width == 0) return true;  // nothing to draw, as on the CPU
    // The target's rows top first: GL's window y counts from the bottom, so y is flipped before it.
    math::Mat4 flip = math::identity();
    math::at(flip, 1, 1) = -1.0;
    const math::Mat4 to_clip = math::multiply(flip, math::multiply(target_pvm, *back));
    const double back_w[4] = {math::at(*back, 3, 0), math::at(*back, 3, 1), math::at(*back, 3, 2), math::at(*back, 3, 3)};

    const bool mesh = (splat == Splat::mesh || splat == Splat::mesh_holes) && sw >= 2 && sh >= 2;  // else points, as on the CPU
    auto use = [&](const GlProgram& program) {
        glUseProgram(program.id());
        glUniform1i(program.uniform("source_depth"), 0);
        glUniform1i(program.uniform("source_color"), 1);
        glUniform1i(program.uniform("layer"), GLint(layer));
        glUniformMatrix4dv(program.uniform("to_clip"), 1, GL_FALSE, to_clip.data());
        glUniform4dv(program.uniform("back_w"), 1, back_w);
        glUniform2i(program.uniform("source_size"), sw, sh);
        glUniform2i(program.uniform("target_size"), gl_->width, gl_->height);
        glUniform1f(program.uniform("far_depth"), codec::far_depth(s.depth_convention));
        const views::WindowToNdc source_depth = views::window_to_ndc(s.depth_range);
        glUniform1d(program.uniform("z_scale"), source_depth.scale);
        glUniform1d(program.uniform("z_offset"), source_depth.offset);
        glUniform1i(program.uniform("target_full_range"), target_.depth_range == DepthRange::minus_one_to_one);
        glUniform1i(program.uniform("mesh"), mesh);
        glUniform1i(program.uniform("adaptive"), splat == Splat::adaptive);
        glUniform1i(program.uniform("holes"), splat == Splat::mesh_holes);
        glUniform1f(program.uniform("edge_ratio"), float(mesh_edge_ratio));
    };
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, layers.depth_texture());
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D_ARRAY, layers.color_texture());
    target_state(gl_->framebuffer, target_.depth_convention);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glBindVertexArray(gl_->vertex_array);
    const GLsizei pixels = GLsizei(std::size_t(sw) * std::size_t(sh));
    if (mesh) {
        use(gl_->mesh);
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(6 * std::size_t(sw - 1) * std::size_t(sh - 1)));
        use(gl_->cut_points);
        glDrawArrays(GL_POINTS, 0, pixels);
    } else {
        use(gl_->points);
        glDrawArrays(GL_POINTS, 0, pixels);
    }
    glBindVertexArray(0);
    glUseProgram(0);
    check_gl("drawing a view");
    return true;
}

void GlReprojector::draw(std::span<const LocalLayer::Triangle> triangles) {
    if (triangles.empty() || gl_->width == 0) return;
    auto& corners = gl_->local_corners;
    corners.clear();
    corners.reserve(3 * triangles.size());
    for (const LocalLayer::Triangle& t : triangles)
        for (int k = 0; k < 3; ++k) corners.push_back({t.x[std::size_t(k)], t.y[std::size_t(k)], t.depth[std::size_t(k)], t.color});
    if (corners.size() > 0x7fffffffu) throw std::runtime_error("GL reprojection: more local triangles than one draw takes");
    glBindBuffer(GL_ARRAY_BUFFER, gl_->local_vertices);
    // A new store each draw: the GPU may still read the last one (GL keeps it until then).
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(corners.size() * sizeof(LocalVertex)), corners.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    target_state(gl_->framebuffer, target_.depth_convention);
    // LocalLayer clipped them to the near and far planes already: float rounding must not cut a sliver off again.
    glEnable(GL_DEPTH_CLAMP);
    glUseProgram(gl_->local.id());
    glUniform2i(gl_->local.uniform("target_size"), gl_->width, gl_->height);
    glBindVertexArray(gl_->local_array);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(corners.size()));
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_CLAMP);
    check_gl("drawing the local layer");
}

bool GlReprojector::draw_asis(const GlViewLayers& layers, std::size_t layer, Rgba8 background) {
    if (!layers.holds(layer) || gl_->width == 0) return false;
    const GlViewLayers::Layer& source = *layers.drawable(layer);
    static_assert(2ull * max_view_extent * max_view_extent < 0x7fffffffull, "the shader's nearest pixel fits an int");
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, layers.depth_texture());
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D_ARRAY, layers.color_texture());
    glBindFramebuffer(GL_FRAMEBUFFER, gl_->framebuffer);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_DITHER);
    const GlProgram& program = gl_->asis;
    glUseProgram(program.id());
    glUniform1i(program.uniform("source_depth"), 0);
    glUniform1i(program.uniform("source_color"), 1);
    glUniform1i(program.uniform("layer"), GLint(layer));
    glUniform2i(program.uniform("source_size"), source.width, source.height);
    glUniform2i(program.uniform("target_size"), gl_->width, gl_->height);
    glUniform1f(program.uniform("far_depth"), codec::far_depth(source.spec.depth_convention));
    glUniform4f(program.uniform("background"), background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, background.a / 255.0f);
    glBindVertexArray(gl_->vertex_array);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glUseProgram(0);
    glEnable(GL_DEPTH_TEST);  // as the other draws leave it
    check_gl("drawing a view as it is");
    return true;
}

void GlReprojector::read(ImageView<Rgba8> color) {
    if (color.width != gl_->width || color.height != gl_->height)
        throw std::invalid_argument("GL reprojection: read into an image of another size than the target's");
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->framebuffer);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ROW_LENGTH, GLint(color.stride));
    glReadPixels(0, 0, gl_->width, gl_->height, GL_RGBA, GL_UNSIGNED_BYTE, color.data);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    check_gl("reading the target back");
}

void GlReprojector::finish() { glFinish(); }

void GlReprojector::read(ImageView<Rgba8> color, ImageView<float> depth) {
    const int w = gl_->width, h = gl_->height;
    if (color.width != w || color.height != h || depth.width != w || depth.height != h)
        throw std::invalid_argument("GL reprojection: read into images of another size than the target's");
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->framebuffer);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ROW_LENGTH, GLint(color.stride));
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, color.data);
    glPixelStorei(GL_PACK_ROW_LENGTH, GLint(depth.stride));
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    check_gl("reading the target back");
}

}  // namespace hrr::displaynode::gl
