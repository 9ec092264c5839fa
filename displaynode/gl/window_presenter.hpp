#pragma once
// display.backend `gl` on a node with monitors: each of its screens that names a `monitor` (CONFIG.md
// screens[].monitor: the name the display server gives it, or its number, 0 first) shown in a window of its
// own (GLFW, OpenGL 3.3 core), fullscreen on that monitor at its own mode (display.fullscreen) or a window of
// the screen's size placed on it. Each tick's image, presented after the swap barrier, is drawn into the
// window scaled to its framebuffer and swapped, waiting for the monitor's vertical blank with display.vsync
// (the node's last window only, so that a node of several windows waits once a tick). `eye: stereo`
// screens: side by side as the node draws them, or with display.stereo_mode `quad-buffer` the left half
// into the back left buffer and the right half into the back right, where the driver offers a stereo
// framebuffer (else side by side, said in the log). Screens without a monitor stay headless (snapshots and
// the status page only). A user's close of a window is ignored: a node stops with the job, never alone.
// Made, used and destroyed on the node's drawing thread (GLFW's windows belong to the thread that made them).

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/config/cluster_config.hpp"
#include "common/image/image.hpp"
#include "displaynode/presenter.hpp"

namespace hrr::displaynode::gl {

class WindowPresenter final : public Presenter {
public:
    // Windows for the screens of display node `rank` that name a monitor; none, and no display server
    // needed, where none does. Throws std::runtime_error, with the reason, where a window cannot be made (no
    // display server, a monitor of that name not there: the monitors that are are listed).
    WindowPresenter(const config::ClusterConfig& config, int rank);
    ~WindowPresenter();
    WindowPresenter(const WindowPresenter&) = delete;
    WindowPresenter& operator=(const WindowPresenter&) = delete;

    void present(const std::string& screen, ImageView<const Rgba8> image) override;
    std::size_t windows() const;
    // What a screen's window shows, drawn again from the last image presented into its back buffer and read
    // there (rows top first; both eyes' buffers side by side where it is quad-buffered); nothing where the
    // screen has no window or nothing was presented. For tests.
    std::optional<Image<Rgba8>> shown(const std::string& screen);
    bool quad_buffered(const std::string& screen) const;

private:
    struct Window;
    std::map<std::string, std::unique_ptr<Window>> windows_;
    bool initialised_ = false;
};

}  // namespace hrr::displaynode::gl
