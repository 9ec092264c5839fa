#pragma once
// An OpenGL context without a window (DESIGN.md: the GL presenter's): EGL on Mesa's surfaceless platform,
// which needs no display server and runs on any GPU driver's EGL or on llvmpipe (what CI has), OpenGL 4.5
// core (clip control, for reversed depth in 0..1 without losing its precision; doubles in shaders). One
// thread makes it current and uses it; drawing goes to framebuffer objects.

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

    void make_current();
    std::string renderer() const;  // GL_RENDERER and GL_VERSION, for the log

private:
    struct Egl;
    std::unique_ptr<Egl> egl_;
};

}  // namespace hrr::displaynode::gl
