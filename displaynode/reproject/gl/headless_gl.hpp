#pragma once
// An OpenGL context without a window (DESIGN.md: the GL presenter's), needing no display server: the first
// GPU EGL enumerates (EGL_EXT_platform_device, as NVIDIA's EGL offers it), else Mesa's surfaceless platform
// (a GPU Mesa drives, or llvmpipe on the CPU where there is none: what CI has). OpenGL 4.5 core (clip
// control, for reversed depth in 0..1 without losing its precision; doubles in shaders). Made current on the
// constructing thread; make_current() before use where another context may have been. Drawing goes to
// framebuffer objects.

#include <memory>
#include <string>

namespace hrr::displaynode::gl {

class HeadlessGl {
public:
    // Throws std::runtime_error, with EGL's reason, where no such context can be made.
    HeadlessGl();
    ~HeadlessGl();
    HeadlessGl(const HeadlessGl&) = delete;
    HeadlessGl& operator=(const HeadlessGl&) = delete;

    // Another context on the same display sharing this one's objects (textures, buffers, fences; not
    // framebuffers or vertex arrays), current nowhere: for another thread (the node's upload thread). Throws
    // std::runtime_error where EGL refuses it.
    std::unique_ptr<HeadlessGl> share() const;

    void make_current();
    // Current no more on this thread. A thread's current context is of one API at a time (libglvnd): a GLX
    // window's context is made current only once this one is released, and the other way round.
    void release();
    std::string renderer() const;  // GL_RENDERER, GL_VERSION and the platform, for the log
    bool software() const;         // llvmpipe or softpipe: Mesa's rasterisers on the CPU

private:
    struct Shared {};
    explicit HeadlessGl(Shared);
    struct Egl;
    std::unique_ptr<Egl> egl_;
};

}  // namespace hrr::displaynode::gl
