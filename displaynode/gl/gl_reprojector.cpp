#include "displaynode/gl/gl_reprojector.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <stdexcept>

#include "common/math/mat4.hpp"
#include "displaynode/gl/gl_program.hpp"
#include "protocol/codec/depth_levels.hpp"

namespace hrr::displaynode::gl {

using namespace protocol;

namespace {

// Every source pixel a point: its projection, kind and splat box as reprojection.cpp's project_row,
// extents and splat_code find them, in double precision; the point is drawn as a point sprite over its box
// (the fragment shader keeps the box's pixels only), at the window depth of the point.
constexpr const char* points_vertex = R"(#version 450 core
uniform sampler2D source_depth;  // R32F, the source's window depth, rows top first
uniform sampler2D source_color;  // RGBA8
uniform dmat4 to_clip;           // source NDC -> target clip, y flipped: the window's y is the target's row
uniform ivec2 source_size;
uniform ivec2 target_size;
uniform float far_depth;         // the source's background
uniform double z_scale, z_offset;  // the source's window depth -> NDC z
uniform bool target_full_range;    // the target's window depth is (z/w + 1)/2, not z/w
uniform bool adaptive;
flat out vec4 color;
flat out ivec4 box;              // pixels [x, z) x [y, w)

// Whether source pixel p is a point inside the target, and its pixel and window depth.
bool project(ivec2 p, out ivec2 pixel, out float depth) {
    pixel = ivec2(0);
    depth = 0.0;
    float d = texelFetch(source_depth, p, 0).r;
    if (d == far_depth || isnan(d)) return false;
    dvec4 ndc = dvec4((2.0lf * p.x + 1.0lf) / source_size.x - 1.0lf, 1.0lf - (2.0lf * p.y + 1.0lf) / source_size.y,
                      z_scale * double(d) + z_offset, 1.0lf);
    dvec4 clip = to_clip * ndc;
    if (!(clip.w > 0.0lf)) return false;
    double z = clip.z / clip.w;
    if (target_full_range) z = 0.5lf * (z + 1.0lf);
    if (!(z >= 0.0lf && z <= 1.0lf)) return false;
    // Judged as stored, in float, as on the CPU.
    float x = float(0.5lf * double(target_size.x) * (clip.x / clip.w + 1.0lf));
    float y = float(0.5lf * double(target_size.y) * (clip.y / clip.w + 1.0lf));
    if (!(x >= 0.0 && x < float(target_size.x) && y >= 0.0 && y < float(target_size.y))) return false;
    pixel = ivec2(x, y);
    depth = float(z);
    return true;
}

void reach(inout ivec4 edges, ivec2 own, ivec2 p) {  // edges: left, top, right, bottom
    ivec2 q;
    float unused;
    bool near = project(p, q, unused) && all(lessThanEqual(abs(q - own), ivec2(3)));
    if (!near) q = own;
    edges.xy = min(edges.xy, q + 1);
    edges.zw = max(edges.zw, q);
}

void main() {
    ivec2 p = ivec2(gl_VertexID % source_size.x, gl_VertexID / source_size.x);
    ivec2 own;
    float depth;
    color = texelFetch(source_color, p, 0);
    gl_PointSize = 1.0;
    if (!project(p, own, depth)) {
        box = ivec4(0);
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside: clipped
        return;
    }
    ivec4 edges = ivec4(own, own + 1);
    if (adaptive) {
        bool right = p.x + 1 < source_size.x, below = p.y + 1 < source_size.y;
        if (right) reach(edges, own, p + ivec2(1, 0));
        if (below) reach(edges, own, p + ivec2(0, 1));
        if (right && below) reach(edges, own, p + ivec2(1, 1));
        edges.xy = max(edges.xy, own - 2);
        edges.zw = min(edges.zw, edges.xy + 3);
    }
    box = ivec4(edges.x, edges.y, edges.z, edges.w);
    vec2 size = vec2(edges.zw - edges.xy);
    vec2 centre = vec2(edges.xy) + 0.5 * size;
    gl_PointSize = max(size.x, size.y);
    gl_Position = vec4(2.0 * centre / vec2(target_size) - 1.0, depth, 1.0);
}
)";

constexpr const char* points_fragment = R"(#version 450 core
flat in vec4 color;
flat in ivec4 box;
out vec4 fragment;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    if (p.x < box.x || p.y < box.y || p.x >= box.z || p.y >= box.w) discard;
    fragment = color;
}
)";

math::Mat4 pvm_of(const ViewSpec& s) { return math::multiply(s.projection, math::multiply(s.view, s.model)); }

}  // namespace

struct GlReprojector::Resources {
    GlProgram points{"GL reprojection (points, adaptive)", points_vertex, points_fragment};
    GLuint vertex_array = 0, framebuffer = 0, color_buffer = 0, depth_buffer = 0;
    GLuint source_depth = 0, source_color = 0;
    int width = 0, height = 0, source_width = 0, source_height = 0;

    Resources() {
        glGenVertexArrays(1, &vertex_array);
        glGenFramebuffers(1, &framebuffer);
        glGenRenderbuffers(1, &color_buffer);
        glGenRenderbuffers(1, &depth_buffer);
        glGenTextures(1, &source_depth);
        glGenTextures(1, &source_color);
    }
    ~Resources() {
        glDeleteTextures(1, &source_color);
        glDeleteTextures(1, &source_depth);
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
        glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_buffer);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_buffer);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw std::runtime_error("GL reprojection: the target's framebuffer (RGBA8, 32-bit float depth) is not complete");
        width = w;
        height = h;
    }

    // The view's images into its textures, reallocated only when the size changes.
    void upload(const DecodedView& v) {
        const int w = v.depth.width(), h = v.depth.height();
        const bool resized = w != source_width || h != source_height;
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        auto texture = [&](GLuint id, GLenum internal, GLenum format, GLenum type, const void* pixels, std::ptrdiff_t stride) {
            glBindTexture(GL_TEXTURE_2D, id);
            glPixelStorei(GL_UNPACK_ROW_LENGTH, GLint(stride));
            if (resized) {
                glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal), w, h, 0, format, type, pixels);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
            } else {
                glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, format, type, pixels);
            }
        };
        const auto depth = v.depth.view();
        const auto color = v.color.view();
        texture(source_depth, GL_R32F, GL_RED, GL_FLOAT, depth.data, depth.stride);
        texture(source_color, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, color.data, color.stride);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
        source_width = w;
        source_height = h;
    }
};

GlReprojector::GlReprojector() : gl_(std::make_unique<Resources>()) {}
GlReprojector::~GlReprojector() = default;

bool GlReprojector::begin(const ViewSpec& target, Rgba8 background) {
    if (target.width == 0 || target.height == 0 || target.width > max_view_extent || target.height > max_view_extent) return false;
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

bool GlReprojector::draw(const DecodedView& source, Splat splat) {
    if (splat != Splat::point && splat != Splat::adaptive) return false;
    const ViewSpec& s = source.view.spec;
    const auto source_pvm = pvm_of(s);
    const auto target_pvm = pvm_of(target_);
    if (!math::all_finite(source_pvm) || !math::all_finite(target_pvm) || math::is_singular(target_pvm)) return false;
    const auto back = math::inverse(source_pvm);
    if (!back) return false;
    const int sw = source.depth.width(), sh = source.depth.height();
    if (sw <= 0 || sh <= 0 || gl_->width == 0) return true;
    // The target's rows top first: GL's window y counts from the bottom, so y is flipped before it.
    math::Mat4 flip = math::identity();
    math::at(flip, 1, 1) = -1.0;
    const math::Mat4 to_clip = math::multiply(flip, math::multiply(target_pvm, *back));
    gl_->upload(source);

    const GLuint program = gl_->points.id();
    glUseProgram(program);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, gl_->source_depth);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, gl_->source_color);
    glUniform1i(gl_->points.uniform("source_depth"), 0);
    glUniform1i(gl_->points.uniform("source_color"), 1);
    glUniformMatrix4dv(gl_->points.uniform("to_clip"), 1, GL_FALSE, to_clip.data());
    glUniform2i(gl_->points.uniform("source_size"), sw, sh);
    glUniform2i(gl_->points.uniform("target_size"), gl_->width, gl_->height);
    glUniform1f(gl_->points.uniform("far_depth"), codec::far_depth(s.depth_convention));
    const bool source_full = s.depth_range == DepthRange::minus_one_to_one;
    glUniform1d(gl_->points.uniform("z_scale"), source_full ? 2.0 : 1.0);
    glUniform1d(gl_->points.uniform("z_offset"), source_full ? -1.0 : 0.0);
    glUniform1i(gl_->points.uniform("target_full_range"), target_.depth_range == DepthRange::minus_one_to_one);
    glUniform1i(gl_->points.uniform("adaptive"), splat == Splat::adaptive);

    // The window depth is the point's own, in 0..1 as the target stores it (clip control: z/w, not (z/w + 1)/2).
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(target_.depth_convention == DepthConvention::standard ? GL_LESS : GL_GREATER);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glBindFramebuffer(GL_FRAMEBUFFER, gl_->framebuffer);
    glBindVertexArray(gl_->vertex_array);
    glDrawArrays(GL_POINTS, 0, GLsizei(std::size_t(sw) * std::size_t(sh)));
    glBindVertexArray(0);
    glUseProgram(0);
    return true;
}

void GlReprojector::read(Image<Rgba8>& color, Image<float>& depth) {
    const int w = gl_->width, h = gl_->height;
    if (color.width() != w || color.height() != h) color = Image<Rgba8>(w, h);
    if (depth.width() != w || depth.height() != h) depth = Image<float>(w, h);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->framebuffer);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ROW_LENGTH, GLint(color.view().stride));
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, color.data());
    glPixelStorei(GL_PACK_ROW_LENGTH, GLint(depth.view().stride));
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
}

}  // namespace hrr::displaynode::gl
