#pragma once
// display.backend `gl` on a node with monitors: each of its screens that names a `monitor` (CONFIG.md
// screens[].monitor: the name the display server gives it, or its number, 0 first) shown in a window of its
// own (GLFW, OpenGL 3.3 core), fullscreen on that monitor at its own mode (display.fullscreen) or an
// undecorated window of the screen's image size placed at the monitor's corner; the cursor hidden. Each
// tick's image, presented after the swap barrier, is drawn into the window scaled to its framebuffer and
// swapped. display.vsync: the node's last window waits for its monitor's vertical blank, the others swap at
// once (so that a node of several windows waits once a tick, not once a window; those others may tear, where
// the driver does not lock them together: NV swap groups would). `eye: stereo` screens: side by side as the
// node draws them (both eyes at full width), or with display.stereo_mode `quad-buffer` the left eye into the
// back left buffer and the right eye into the back right, where the driver offers a stereo framebuffer (else
// side by side, said in the log). Screens without a monitor stay headless (snapshots and the status page
// only). A user's close of a window is ignored: a node stops with the job; a display server that goes away
// ends the node's process (Xlib's rule). One presenter a process, made, used and destroyed on its main
// thread (GLFW's rule); a window's context is current only inside present() and shown(), so that the
// node's headless reprojection (EGL) can take its turn on the same thread.

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/config/cluster_config.hpp"
#include "common/image/image.hpp"
#include "displaynode/present/presenter.hpp"

namespace hrr::displaynode::gl {

class WindowPresenter final : public Presenter {
public:
    // Windows for the screens of display node `rank` that name a monitor; none, and no display server
    // needed, where none does. Throws std::runtime_error, with the reason, where a window cannot be made (no
    // display server, a monitor of that name not there: the monitors that are are listed), and
    // std::logic_error for a second presenter in the process.
    WindowPresenter(const config::ClusterConfig& config, int rank);
    ~WindowPresenter();
    WindowPresenter(const WindowPresenter&) = delete;
    WindowPresenter& operator=(const WindowPresenter&) = delete;

    void present(const std::string& screen, ImageView<const Rgba8> image, bool redrawn) override;
    std::size_t windows() const;
    // What a screen's window shows, drawn again from the last image presented into its back buffer and read
    // there (rows top first; both eyes' buffers side by side where it is quad-buffered); nothing where the
    // screen has no window or nothing was presented. For tests: a window's front buffer is the display
    // server's to keep.
    std::optional<Image<Rgba8>> shown(const std::string& screen);
    bool quad_buffered(const std::string& screen) const;

private:
    struct Window;
    std::map<std::string, std::unique_ptr<Window>> windows_;
    bool initialised_ = false;
};

}  // namespace hrr::displaynode::gl
