#include "displaynode/reproject/gl/gl_view_layers.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>

#include "displaynode/reproject/gl/gl_program.hpp"

namespace hrr::displaynode::gl {

namespace {

// The texture arrays' budget: a frame's own (its most pixels, of colour and depth). Views of mixed
// shapes in one array could take far more (each layer is the widest by the tallest).
constexpr std::uint64_t max_array_bytes = FrameStore::max_frame_pixels * (sizeof(float) + sizeof(Rgba8));
// A staging buffer or the arrays over this and over four times what is needed are made again, smaller.
constexpr std::uint64_t shrink_above_bytes = std::uint64_t{64} << 20;

// Until the GPU has passed the fence (ten seconds at most: then it is taken as hung).
void wait_for(GLsync fence, const char* what) {
    for (int waited = 0;; ++waited) {
        const GLenum r = glClientWaitSync(fence, GL_SYNC_FLUSH_COMMANDS_BIT, 1'000'000'000);
        if (r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED) return;
        if (r == GL_WAIT_FAILED || waited == 9) throw std::runtime_error(std::string("GL reprojection: the GPU did not finish ") + what + " in 10 s");
    }
}

}  // namespace

// A pixel buffer the CPU writes through a persistent, coherent mapping, and the fence of the last transfer
// out of it: it is written again only once the GPU has passed that fence.
struct StagingRing::Buffer {
    GLuint buffer = 0;
    std::size_t capacity = 0;
    std::uint8_t* mapped = nullptr;
    GLsync fence = nullptr;

    ~Buffer() { release(); }

    void release() {
        if (fence) glDeleteSync(fence);
        fence = nullptr;
        if (buffer) {
            if (mapped) glUnmapNamedBuffer(buffer);
            glDeleteBuffers(1, &buffer);
        }
        buffer = 0;
        capacity = 0;
        mapped = nullptr;
    }

    // Once the GPU is done with it, room for `bytes` (made again, smaller, where it is far larger).
    void prepare(std::size_t bytes) {
        if (fence) {
            // The transfer of two uploads ago: long done, unless the GPU is far behind; then this waits, as a full queue must.
            wait_for(fence, "a texture upload");
            glDeleteSync(fence);
            fence = nullptr;
        }
        if (bytes <= capacity && !(capacity > shrink_above_bytes && capacity > 4 * bytes)) return;
        release();
        const GLbitfield flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
        glGenBuffers(1, &buffer);
        glBindBuffer(GL_PIXEL_UNPACK_BUFFER, buffer);
        glBufferStorage(GL_PIXEL_UNPACK_BUFFER, GLsizeiptr(bytes), nullptr, flags);
        mapped = static_cast<std::uint8_t*>(glMapBufferRange(GL_PIXEL_UNPACK_BUFFER, 0, GLsizeiptr(bytes), flags));
        glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
        if (!mapped) {
            release();
            check_gl("mapping a pixel buffer");
            throw std::runtime_error("GL reprojection: a pixel buffer of " + std::to_string(bytes) + " bytes could not be mapped");
        }
        capacity = bytes;
        check_gl("a pixel buffer's storage");
    }
};

StagingRing::StagingRing() {
    for (int i = 0; i < 2; ++i) buffers_.push_back(std::make_unique<Buffer>());
}

StagingRing::~StagingRing() = default;

StagingRing::Buffer& StagingRing::next(std::size_t bytes) {
    Buffer& buffer = *buffers_[next_];
    next_ = (next_ + 1) % buffers_.size();
    buffer.prepare(bytes);
    return buffer;
}

GlViewLayers::GlViewLayers() {
    GLint texture = 0, array = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &texture);
    glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &array);
    max_source_ = std::min(texture, int(protocol::max_view_extent));
    max_layers_ = array;
    glGenTextures(1, &depth_texture_);
    glGenTextures(1, &color_texture_);
    check_gl("making the views' textures");
}

GlViewLayers::~GlViewLayers() {
    if (handed_over_) glDeleteSync(static_cast<GLsync>(handed_over_));
    glDeleteTextures(1, &color_texture_);
    glDeleteTextures(1, &depth_texture_);
}

bool GlViewLayers::holds(std::size_t layer) const { return layer < layers_.size() && layers_[layer].held; }

const GlViewLayers::Layer* GlViewLayers::drawable(std::size_t layer) const {
    if (layer >= layers_.size() || !(layers_[layer].held || layers_[layer].empty)) return nullptr;
    return &layers_[layer];
}

void GlViewLayers::forget(std::size_t layers_to_come) {
    layers_.clear();
    fresh_frame_ = true;
    planned_layers_ = std::min<std::size_t>(layers_to_come, std::size_t(std::max(max_layers_, 0)));
}

void GlViewLayers::hand_over() {
    if (handed_over_) glDeleteSync(static_cast<GLsync>(handed_over_));
    handed_over_ = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    // Another context waits on a fence only once it is flushed: else it may wait for ever.
    glFlush();
    check_gl("handing the views' layers over");
}

void GlViewLayers::take_over() {
    if (!handed_over_) return;
    glWaitSync(static_cast<GLsync>(handed_over_), 0, GL_TIMEOUT_IGNORED);
    glDeleteSync(static_cast<GLsync>(handed_over_));
    handed_over_ = nullptr;
    check_gl("taking the views' layers over");
}

// The array textures made w × h × n (what they held is gone).
void GlViewLayers::size_arrays(int w, int h, int n) {
    array_width_ = array_height_ = array_layers_ = 0;  // until the storage is there
    for (auto [id, internal, format, type] : {std::tuple{depth_texture_, GL_R32F, GL_RED, GL_FLOAT},
                                              std::tuple{color_texture_, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE}}) {
        glBindTexture(GL_TEXTURE_2D_ARRAY, id);
        glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GLint(internal), w, h, n, 0, GLenum(format), GLenum(type), nullptr);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 0);
    }
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    check_gl("the views' texture arrays");
    array_width_ = w;
    array_height_ = h;
    array_layers_ = n;
}

// The table changes only once the transfer is issued: on a throw, no layer is held.
void GlViewLayers::upload(std::span<const LayerUpload> uploads, StagingRing& staging, ThreadPool* pool) {
    try {
        upload_or_throw(uploads, staging, pool);
    } catch (...) {
        layers_.clear();
        throw;
    }
}

void GlViewLayers::upload_or_throw(std::span<const LayerUpload> uploads, StagingRing& staging, ThreadPool* pool) {
    std::vector<Layer> next = layers_;
    struct Copy {
        std::size_t layer;
        const DecodedView* view;
        std::size_t depth_at, color_at;
    };
    std::vector<Copy> copies;
    std::size_t bytes = 0;
    for (const auto& [layer, view] : uploads) {
        if (layer >= std::size_t(max_layers_)) continue;  // never held: draw() refuses it
        if (layer >= next.size()) next.resize(layer + 1);
        Layer& l = next[layer];
        l.spec = view->view.spec;
        l.width = view->depth.width();
        l.height = view->depth.height();
        l.empty = l.width == 0 || l.height == 0;
        l.held = !l.empty && l.width <= max_source_ && l.height <= max_source_ && view->color.width() == l.width &&
                 view->color.height() == l.height;
        if (!l.held) continue;
        const std::size_t pixels = std::size_t(l.width) * std::size_t(l.height);
        copies.push_back({layer, view, bytes, bytes + pixels * sizeof(float)});
        bytes += pixels * (sizeof(float) + sizeof(Rgba8));
    }
    if (copies.empty()) {
        layers_ = std::move(next);
        return;
    }
    // The arrays as large as the layers held need: made again where they are smaller, or far larger.
    int w = 1, h = 1;
    for (const Layer& l : next)
        if (l.held) {
            w = std::max(w, l.width);
            h = std::max(h, l.height);
        }
    // As many layers as the frame will want (forget() says), so that its eyes' uploads do not make them again
    // each; no more than those held where the plan would not fit the budget.
    const auto bytes_for = [&](std::size_t layers) { return std::uint64_t(w) * std::uint64_t(h) * std::uint64_t(layers) * (sizeof(float) + sizeof(Rgba8)); };
    std::size_t layers_wanted = std::max(next.size(), planned_layers_);
    if (bytes_for(layers_wanted) > max_array_bytes) layers_wanted = next.size();
    const int n = int(layers_wanted);
    const std::uint64_t needed = bytes_for(layers_wanted);
    const std::uint64_t allocated =
        std::uint64_t(array_width_) * std::uint64_t(array_height_) * std::uint64_t(array_layers_) * (sizeof(float) + sizeof(Rgba8));
    if (needed > max_array_bytes) {  // views of shapes too mixed to share an array: none of this upload is held
        for (const Copy& c : copies) next[c.layer].held = false;
        layers_ = std::move(next);
        return;
    }
    // Smaller only at a frame's first upload: its later ones must not lose what its earlier ones wrote.
    const bool shrink = fresh_frame_ && allocated > shrink_above_bytes && allocated > 4 * needed;
    fresh_frame_ = false;
    if (w > array_width_ || h > array_height_ || n > array_layers_ || shrink) {
        size_arrays(w, h, n);
        for (Layer& l : next) l.held = false;  // what the old arrays held is gone
        for (const Copy& c : copies) next[c.layer].held = true;
    }
    StagingRing::Buffer& buffer = staging.next(bytes);
    // The copy into the mapped buffer, a band of every view's rows a task.
    auto copy = [&](std::size_t band, std::size_t bands) {
        for (const Copy& c : copies) {
            const Layer& l = next[c.layer];
            const auto depth = c.view->depth.view();
            const auto color = c.view->color.view();
            const int y0 = int(band * std::size_t(l.height) / bands), y1 = int((band + 1) * std::size_t(l.height) / bands);
            for (int y = y0; y < y1; ++y) {
                std::memcpy(buffer.mapped + c.depth_at + std::size_t(y) * std::size_t(l.width) * sizeof(float), depth.row(y),
                            std::size_t(l.width) * sizeof(float));
                std::memcpy(buffer.mapped + c.color_at + std::size_t(y) * std::size_t(l.width) * sizeof(Rgba8), color.row(y),
                            std::size_t(l.width) * sizeof(Rgba8));
            }
        }
    };
    if (pool && pool->parallelism() > 1) {
        const std::size_t bands = pool->parallelism();
        pool->parallel_for(bands, [&](std::size_t band) { copy(band, bands); });
    } else {
        copy(0, 1);
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, buffer.buffer);
    for (const Copy& c : copies) {
        const Layer& l = next[c.layer];
        glBindTexture(GL_TEXTURE_2D_ARRAY, depth_texture_);
        glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, GLint(c.layer), l.width, l.height, 1, GL_RED, GL_FLOAT,
                        reinterpret_cast<const void*>(c.depth_at));
        glBindTexture(GL_TEXTURE_2D_ARRAY, color_texture_);
        glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, GLint(c.layer), l.width, l.height, 1, GL_RGBA, GL_UNSIGNED_BYTE,
                        reinterpret_cast<const void*>(c.color_at));
    }
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    buffer.fence = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    check_gl("uploading views");
    layers_ = std::move(next);
}

}  // namespace hrr::displaynode::gl
