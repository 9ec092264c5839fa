#include "displaynode/gl/headless_gl.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdio>
#include <stdexcept>
#include <string_view>

namespace hrr::displaynode::gl {

struct HeadlessGl::Egl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
};

namespace {

[[noreturn]] void fail(const std::string& what) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
    throw std::runtime_error("headless OpenGL: " + what + " (EGL error " + code + ")");
}

}  // namespace

HeadlessGl::HeadlessGl() : egl_(std::make_unique<Egl>()) {
    const char* extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!extensions || std::string_view(extensions).find("EGL_MESA_platform_surfaceless") == std::string_view::npos)
        throw std::runtime_error("headless OpenGL: this EGL has no surfaceless platform (EGL_MESA_platform_surfaceless; apt-get install libegl-mesa0)");
    egl_->display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (egl_->display == EGL_NO_DISPLAY) fail("no surfaceless display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(egl_->display, &major, &minor)) fail("eglInitialize failed");
    if (!eglBindAPI(EGL_OPENGL_API)) fail("EGL has no desktop OpenGL");
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    // No config: the context draws into framebuffer objects only (EGL_KHR_no_config_context).
    egl_->context = eglCreateContext(egl_->display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
    if (egl_->context == EGL_NO_CONTEXT) fail("no OpenGL 4.5 core context");
    make_current();
}

// The display stays initialised: EGL has one a platform for the whole process, and terminating it would end
// every other context on it.
HeadlessGl::~HeadlessGl() {
    if (egl_->display == EGL_NO_DISPLAY) return;
    eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (egl_->context != EGL_NO_CONTEXT) eglDestroyContext(egl_->display, egl_->context);
}

void HeadlessGl::make_current() {
    if (!eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context)) fail("eglMakeCurrent failed");
}

std::string HeadlessGl::renderer() const {
    auto text = [](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s ? s : "?");
    };
    return text(GL_RENDERER) + ", OpenGL " + text(GL_VERSION);
}

}  // namespace hrr::displaynode::gl
