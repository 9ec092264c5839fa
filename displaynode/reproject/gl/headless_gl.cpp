#include "displaynode/reproject/gl/headless_gl.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdio>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace hrr::displaynode::gl {

struct HeadlessGl::Egl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    std::string platform;  // which EGL platform gave it, for the log
};

namespace {

std::string egl_error() {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
    return code;
}

bool has_extension(const char* list, std::string_view name) {
    if (!list) return false;
    for (std::string_view rest(list); !rest.empty();) {
        const auto space = rest.find(' ');
        if (rest.substr(0, space) == name) return true;
        if (space == std::string_view::npos) break;
        rest.remove_prefix(space + 1);
    }
    return false;
}

// An OpenGL 4.5 core context without a config or surface on `display`, sharing objects with `share` where
// that is one, current on this thread where `current`; EGL_NO_CONTEXT (display left initialised) with the
// reason in `why` where it cannot be had.
EGLContext context_on(EGLDisplay display, std::string& why, EGLContext share = EGL_NO_CONTEXT, bool current = true) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) {
        why = "eglInitialize failed (EGL error " + egl_error() + ")";
        return EGL_NO_CONTEXT;
    }
    const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
    for (const char* needed : {"EGL_KHR_no_config_context", "EGL_KHR_surfaceless_context"})
        if (!has_extension(extensions, needed)) {
            why = std::string("its EGL lacks ") + needed;
            return EGL_NO_CONTEXT;
        }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        why = "its EGL has no desktop OpenGL";
        return EGL_NO_CONTEXT;
    }
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                 EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    // No config: the context draws into framebuffer objects only.
    const EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, share, attributes);
    if (context == EGL_NO_CONTEXT) {
        why = "no OpenGL 4.5 core context (EGL error " + egl_error() + ")";
        return EGL_NO_CONTEXT;
    }
    if (current && !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
        why = "eglMakeCurrent failed (EGL error " + egl_error() + ")";
        eglDestroyContext(display, context);
        return EGL_NO_CONTEXT;
    }
    return context;
}

bool software_renderer(const std::string& renderer) {
    return renderer.find("llvmpipe") != std::string::npos || renderer.find("softpipe") != std::string::npos;
}

std::string gl_string(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "?";
}

}  // namespace

// Which display: first the GPUs EGL enumerates (EGL_EXT_platform_device: NVIDIA's EGL has no surfaceless
// platform, and under glvnd that one is Mesa's alone), the first with a hardware renderer; else Mesa's
// surfaceless platform, which is a GPU's where Mesa drives it and llvmpipe where there is none.
HeadlessGl::HeadlessGl() : egl_(std::make_unique<Egl>()) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    std::vector<std::string> tried;
    if (has_extension(client, "EGL_EXT_device_enumeration") && has_extension(client, "EGL_EXT_platform_device")) {
        const auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (query_devices && query_devices(16, devices, &count))
            for (EGLint i = 0; i < count; ++i) {
                const EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                if (display == EGL_NO_DISPLAY) continue;
                std::string why;
                const EGLContext context = context_on(display, why);
                if (context == EGL_NO_CONTEXT) {
                    tried.push_back("device " + std::to_string(i) + ": " + why);
                    continue;
                }
                if (software_renderer(gl_string(GL_RENDERER))) {  // Mesa's software device: the surfaceless platform below gives the same
                    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
                    eglDestroyContext(display, context);
                    continue;
                }
                *egl_ = {display, context, "EGL device " + std::to_string(i)};
                return;
            }
    }
    if (!has_extension(client, "EGL_MESA_platform_surfaceless")) {
        std::string text = "headless OpenGL: no GPU EGL could open, and this EGL has no surfaceless platform (apt-get install libegl-mesa0)";
        for (const auto& t : tried) text += "; " + t;
        throw std::runtime_error(text);
    }
    const EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) throw std::runtime_error("headless OpenGL: no surfaceless display (EGL error " + egl_error() + ")");
    std::string why;
    const EGLContext context = context_on(display, why);
    if (context == EGL_NO_CONTEXT) throw std::runtime_error("headless OpenGL on the surfaceless platform: " + why);
    *egl_ = {display, context, "Mesa's surfaceless platform"};
}

std::unique_ptr<HeadlessGl> HeadlessGl::share() const {
    std::string why;
    const EGLContext context = context_on(egl_->display, why, egl_->context, false);
    if (context == EGL_NO_CONTEXT) throw std::runtime_error("headless OpenGL: a context sharing the first's objects: " + why);
    std::unique_ptr<HeadlessGl> shared(new HeadlessGl(Shared{}));
    *shared->egl_ = {egl_->display, context, egl_->platform};
    return shared;
}

HeadlessGl::HeadlessGl(Shared) : egl_(std::make_unique<Egl>()) {}

// The display stays initialised: EGL has one display a platform (and device) for the whole process, and
// terminating it would end every other context on it.
HeadlessGl::~HeadlessGl() {
    if (egl_->context == EGL_NO_CONTEXT) return;
    if (eglGetCurrentContext() == egl_->context) eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(egl_->display, egl_->context);
}

void HeadlessGl::make_current() {
    if (eglGetCurrentContext() == egl_->context) return;
    if (!eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context))
        throw std::runtime_error("headless OpenGL: eglMakeCurrent failed (EGL error " + egl_error() + ")");
}

void HeadlessGl::release() {
    if (eglGetCurrentContext() == egl_->context) eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

bool HeadlessGl::software() const { return software_renderer(gl_string(GL_RENDERER)); }

std::string HeadlessGl::renderer() const {
    return gl_string(GL_RENDERER) + ", OpenGL " + gl_string(GL_VERSION) + ", by " + egl_->platform +
           (software() ? " (a software rasteriser on the CPU cores: no GPU found)" : "");
}

}  // namespace hrr::displaynode::gl
