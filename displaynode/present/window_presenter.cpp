#include "displaynode/present/window_presenter.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <stdexcept>
#include <vector>

#include "displaynode/reproject/gl/gl_program.hpp"

namespace hrr::displaynode::gl {

namespace {

// GLFW says why a call failed through a callback: the last reason, for the exception that follows.
thread_local std::string glfw_reason;
void on_glfw_error(int code, const char* description) { glfw_reason = std::to_string(code) + ": " + (description ? description : "?"); }

std::runtime_error glfw_failure(const std::string& what) {
    return std::runtime_error(what + (glfw_reason.empty() ? std::string() : " (GLFW " + glfw_reason + ")"));
}

// One presenter a process: glfwTerminate of one would end the other's windows.
std::atomic<int> presenters{0};

// A window's context current for the scope, and no context after it (a throw included): the headless
// reprojection's EGL context cannot be made current while a GLX one is (libglvnd refuses it).
class Current {
public:
    explicit Current(GLFWwindow* window) {
        glfwMakeContextCurrent(window);
        if (glfwGetCurrentContext() != window) throw glfw_failure("a window's OpenGL context could not be made current");
    }
    ~Current() { glfwMakeContextCurrent(nullptr); }
    Current(const Current&) = delete;
    Current& operator=(const Current&) = delete;
};

// A triangle over the whole window, sampling the image's columns [span.x, span.y] (0..1); rows top first.
constexpr const char* blit_vertex = R"(#version 330 core
uniform vec2 span;
out vec2 uv;
void main() {
    vec2 corner = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    uv = vec2(mix(span.x, span.y, corner.x), 1.0 - corner.y);
    gl_Position = vec4(2.0 * corner - 1.0, 0.0, 1.0);
}
)";

constexpr const char* blit_fragment = R"(#version 330 core
uniform sampler2D image;
in vec2 uv;
out vec4 color;
void main() { color = texture(image, uv); }
)";

GLFWmonitor* monitor_named(const std::string& name) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    std::string known;
    for (int i = 0; i < count; ++i) {
        const char* n = glfwGetMonitorName(monitors[i]);
        if (n && name == n) return monitors[i];
        known += (known.empty() ? "" : ", ") + std::to_string(i) + " '" + (n ? n : "") + "'";
    }
    const bool number = !name.empty() && name.size() < 4 && std::all_of(name.begin(), name.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
    if (number && std::stoi(name) < count) return monitors[std::stoi(name)];
    throw std::runtime_error("no monitor '" + name + "': the display server has " + (known.empty() ? std::string("none") : known));
}

}  // namespace

struct WindowPresenter::Window {
    GLFWwindow* window = nullptr;
    bool quad = false;  // quad-buffered stereo
    std::unique_ptr<GlProgram> blit;
    GLuint vertex_array = 0, texture = 0;
    int image_width = 0, image_height = 0;

    // The image into the back buffer(s), scaled to the window's framebuffer.
    void draw() const {
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(window, &fw, &fh);
        glViewport(0, 0, fw, fh);
        glDisable(GL_DEPTH_TEST);
        glUseProgram(blit->id());
        glUniform1i(blit->uniform("image"), 0);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, texture);
        glBindVertexArray(vertex_array);
        auto eye = [&](GLenum buffer, float from, float to) {
            glDrawBuffer(buffer);
            glUniform2f(blit->uniform("span"), from, to);
            glDrawArrays(GL_TRIANGLES, 0, 3);
        };
        if (quad) {
            eye(GL_BACK_LEFT, 0.0f, 0.5f);
            eye(GL_BACK_RIGHT, 0.5f, 1.0f);
        } else {
            eye(GL_BACK, 0.0f, 1.0f);
        }
        glBindVertexArray(0);
    }

    ~Window() {
        if (!window) return;
        glfwMakeContextCurrent(window);
        if (glfwGetCurrentContext() == window) {  // its objects deleted in its own context, or not at all
            blit.reset();
            glDeleteTextures(1, &texture);
            glDeleteVertexArrays(1, &vertex_array);
        }
        glfwMakeContextCurrent(nullptr);
        glfwDestroyWindow(window);
    }
};

WindowPresenter::WindowPresenter(const config::ClusterConfig& config, int rank) {
    std::vector<const config::ScreenConfig*> shown;
    for (const config::ScreenConfig& s : config.screens)
        if (s.node == rank && !s.monitor.empty()) shown.push_back(&s);
    if (shown.empty()) return;
    if (presenters.fetch_add(1) != 0) {
        presenters.fetch_sub(1);
        throw std::logic_error("one window presenter a process: GLFW has one set of windows");
    }
    glfwSetErrorCallback(on_glfw_error);
    glfw_reason.clear();
    if (!glfwInit()) {
        presenters.fetch_sub(1);
        throw glfw_failure("screen '" + shown.front()->name + "' names monitor '" + shown.front()->monitor +
                           "', but no display server answers (is DISPLAY set?)");
    }
    initialised_ = true;
    try {
        for (std::size_t i = 0; i < shown.size(); ++i) {
            const config::ScreenConfig& s = *shown[i];
            GLFWmonitor* monitor = monitor_named(s.monitor);
            const GLFWvidmode* mode = glfwGetVideoMode(monitor);
            const bool stereo = s.eye == config::Eye::stereo, want_quad = stereo && config.display.stereo_mode == config::StereoMode::quad_buffer;
            const bool full = config.display.fullscreen && mode;
            auto make = [&](bool quad) {
                glfw_reason.clear();
                glfwDefaultWindowHints();
                glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
                glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
                glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
                glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
                glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
                glfwWindowHint(GLFW_DECORATED, GLFW_FALSE);
                glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);       // shown once it is where it belongs
                glfwWindowHint(GLFW_AUTO_ICONIFY, GLFW_FALSE);  // a CAVE's fullscreen windows stay when another takes the focus
                glfwWindowHint(GLFW_STEREO, quad ? GLFW_TRUE : GLFW_FALSE);
                if (mode) {  // fullscreen at the monitor's own mode: no mode switch
                    glfwWindowHint(GLFW_RED_BITS, mode->redBits);
                    glfwWindowHint(GLFW_GREEN_BITS, mode->greenBits);
                    glfwWindowHint(GLFW_BLUE_BITS, mode->blueBits);
                    glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
                }
                // The node draws a stereo screen's two eyes side by side, each at the screen's size: a
                // side-by-side window is that wide, a quad-buffered one shows an eye in each buffer.
                const int w = full ? mode->width : (stereo && !quad ? 2 * s.size[0] : s.size[0]), h = full ? mode->height : s.size[1];
                GLFWwindow* made = glfwCreateWindow(w, h, ("hrr " + s.name).c_str(), full ? monitor : nullptr, nullptr);
                if (made && !full) {
                    int x = 0, y = 0;
                    glfwGetMonitorPos(monitor, &x, &y);
                    glfwSetWindowPos(made, x, y);
                }
                return made;
            };
            auto w = std::make_unique<Window>();
            if (want_quad) {
                w->window = make(true);
                w->quad = w->window != nullptr;
                if (!w->window)
                    spdlog::warn("screen '{}': the driver offers no quad-buffered stereo ({}); both eyes side by side", s.name, glfw_reason);
            }
            if (!w->window) w->window = make(false);
            if (!w->window) throw glfw_failure("screen '" + s.name + "': no window on monitor '" + s.monitor + "'");
            glfwSetInputMode(w->window, GLFW_CURSOR, GLFW_CURSOR_HIDDEN);
            glfwShowWindow(w->window);
            Current current(w->window);
            // vsync on the node's last window only: one wait for the vertical blank a tick, not one a window.
            glfwSwapInterval(config.display.vsync && i + 1 == shown.size() ? 1 : 0);
            w->blit = std::make_unique<GlProgram>("window presenter", blit_vertex, blit_fragment);
            glGenVertexArrays(1, &w->vertex_array);
            glGenTextures(1, &w->texture);
            glBindTexture(GL_TEXTURE_2D, w->texture);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(w->window, &fw, &fh);
            spdlog::info("rank {}: screen '{}' in a {}x{} window on monitor '{}'{}{}", rank, s.name, fw, fh, s.monitor, full ? ", fullscreen" : "",
                         w->quad ? ", quad-buffered stereo" : "");
            windows_[s.name] = std::move(w);
        }
    } catch (...) {
        windows_.clear();
        glfwTerminate();
        initialised_ = false;
        presenters.fetch_sub(1);
        throw;
    }
}

WindowPresenter::~WindowPresenter() {
    windows_.clear();
    if (!initialised_) return;
    glfwTerminate();
    presenters.fetch_sub(1);
}

std::size_t WindowPresenter::windows() const { return windows_.size(); }

bool WindowPresenter::quad_buffered(const std::string& screen) const {
    const auto it = windows_.find(screen);
    return it != windows_.end() && it->second->quad;
}

void WindowPresenter::present(const std::string& screen, ImageView<const Rgba8> image, bool redrawn) {
    const auto it = windows_.find(screen);
    if (it == windows_.end() || image.width <= 0 || image.height <= 0) return;
    Window& w = *it->second;
    Current current(w.window);
    glBindTexture(GL_TEXTURE_2D, w.texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, GLint(image.stride));
    if (image.width != w.image_width || image.height != w.image_height) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, image.data);
        w.image_width = image.width;
        w.image_height = image.height;
    } else if (redrawn) {  // else the texture holds this image already: drawn and swapped again, not uploaded
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.data);
    }
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    w.draw();
    glfwSwapBuffers(w.window);
    glfwPollEvents();
    glfwSetWindowShouldClose(w.window, GLFW_FALSE);
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) spdlog::warn("screen '{}': GL error 0x{:04x} presenting", screen, unsigned(error));
}

std::optional<Image<Rgba8>> WindowPresenter::shown(const std::string& screen) {
    const auto it = windows_.find(screen);
    if (it == windows_.end()) return std::nullopt;
    Window& w = *it->second;
    if (w.image_width == 0) return std::nullopt;
    Current current(w.window);
    // A window's front buffer is the display server's to keep (an unmapped or covered one's pixels are
    // undefined): the last image is drawn again into the back buffer and read there, before any swap.
    w.draw();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(w.window, &fw, &fh);
    const int eyes = w.quad ? 2 : 1;
    Image<Rgba8> out(fw * eyes, fh);
    std::vector<Rgba8> rows(std::size_t(fw) * std::size_t(fh));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    for (int eye = 0; eye < eyes; ++eye) {
        glReadBuffer(w.quad ? (eye == 0 ? GL_BACK_LEFT : GL_BACK_RIGHT) : GL_BACK);
        glReadPixels(0, 0, fw, fh, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
        for (int y = 0; y < fh; ++y)  // GL's rows bottom first
            std::copy_n(rows.data() + std::size_t(fh - 1 - y) * std::size_t(fw), fw, out.view().row(y) + eye * fw);
    }
    return out;
}

}  // namespace hrr::displaynode::gl
