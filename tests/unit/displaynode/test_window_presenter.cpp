// Screens in windows (display.backend gl, screens[].monitor) on a display server of the test's own (Xvfb,
// Mesa's llvmpipe drawing): a screen that names a monitor is shown in a window, at its own size or
// fullscreen at the monitor's mode, pixel for pixel what the node presented; screens without one stay
// headless; quad-buffered stereo where the driver has none falls back to side by side; a monitor that is not
// there, or no display server, is a clear error. The windows and the GPU's headless reprojection take turns
// on one thread, as on a node.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/config/config_loader.hpp"
#include "displaynode/reproject/eye_reprojection.hpp"
#include "displaynode/reproject/gl/gl_eye_reprojection.hpp"
#include "displaynode/present/window_presenter.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "tests/support/test_views.hpp"
#include "tests/support/xvfb.hpp"

using namespace hrr;
using namespace hrr::displaynode;

namespace {

test::Xvfb& display_server() {
    static test::Xvfb server;  // one a test process, stopped at its exit
    return server;
}

config::ScreenConfig screen(const std::string& name, int node, int w, int h, const std::string& monitor, config::Eye eye = config::Eye::mono) {
    config::ScreenConfig s;
    s.name = name;
    s.node = node;
    s.size = {w, h};
    s.monitor = monitor;
    s.eye = eye;
    return s;
}

config::ClusterConfig windows_config(std::vector<config::ScreenConfig> screens, bool fullscreen) {
    config::ClusterConfig c;
    c.display.backend = config::Backend::gl;
    c.display.fullscreen = fullscreen;
    c.display.vsync = false;  // Xvfb has no vertical blank to wait for
    c.screens = std::move(screens);
    return c;
}

// Blocks of 16×16 pixels, each its own colour: a scaled image keeps them flat inside.
Image<Rgba8> blocks(int w, int h) {
    Image<Rgba8> image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) image.at(x, y) = Rgba8{std::uint8_t(x / 16 * 23), std::uint8_t(y / 16 * 31), std::uint8_t((x / 16 + y / 16) * 7), 255};
    return image;
}

std::size_t pixels_differing(const Image<Rgba8>& a, const Image<Rgba8>& b) {
    std::size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) n += !(a.at(x, y) == b.at(x, y));
    return n;
}

}  // namespace

TEST(WindowPresenter, AScreenNamingAMonitorIsShownInAWindowPixelForPixelAndTheOthersStayHeadless) {
    display_server();
    gl::WindowPresenter windows(windows_config({screen("left", 1, 320, 240, "screen"), screen("right", 1, 320, 240, ""),
                                                screen("elsewhere", 2, 320, 240, "0")},
                                               false),
                                1);
    EXPECT_EQ(windows.windows(), 1u);  // rank 1's screen with a monitor; rank 2's is not this node's
    const Image<Rgba8> image = blocks(320, 240);
    windows.present("left", image.view(), true);
    windows.present("right", image.view(), true);  // headless: nothing to show it in
    const auto shown = windows.shown("left");
    ASSERT_TRUE(shown);
    ASSERT_EQ(shown->width(), 320);
    ASSERT_EQ(shown->height(), 240);
    EXPECT_EQ(pixels_differing(*shown, image), 0u);
    EXPECT_FALSE(windows.shown("right"));
    // The next tick's image replaces it.
    Image<Rgba8> next = blocks(320, 240);
    next.at(5, 7) = Rgba8{255, 0, 255, 255};
    windows.present("left", next.view(), true);
    EXPECT_EQ(pixels_differing(*windows.shown("left"), next), 0u);
    // A tick that did not draw presents the same image again: shown as the window holds it, not uploaded again
    // (the image given is the one the node kept; here another, to tell the two apart).
    windows.present("left", image.view(), false);
    EXPECT_EQ(pixels_differing(*windows.shown("left"), next), 0u);
    windows.present("left", image.view(), true);
    EXPECT_EQ(pixels_differing(*windows.shown("left"), image), 0u);
}

// config/cave-10+1.json read as each of its display nodes reads it (its keys and token, under /etc/hrr, are the
// head node's to check): what a site starts from drives its projectors, every screen in a window of its own,
// fullscreen on its node's monitor, synchronised to its vertical blank, one node an eye.
TEST(WindowPresenter, TheCaveExampleShowsEachNodesScreenFullscreenOnItsMonitor) {
    std::string why;
    const auto loaded = config::load_config_file(HRR_CAVE_CONFIG, &why, config::NamedFiles::meshes_only);
    ASSERT_TRUE(loaded) << why;
    ASSERT_TRUE(loaded->config) << loaded->errors.front().line();
    const config::ClusterConfig& cave = *loaded->config;
    EXPECT_EQ(cave.display.backend, config::Backend::gl);
    EXPECT_TRUE(cave.display.fullscreen);
    EXPECT_TRUE(cave.display.vsync);
    ASSERT_EQ(cave.nodes.size(), 11u);
    display_server();
    for (const config::NodeConfig& node : cave.nodes) {
        gl::WindowPresenter windows(cave, node.rank);  // one presenter a process at a time, as on a node
        std::size_t screens = 0;
        for (const config::ScreenConfig& s : cave.screens) {
            if (s.node != node.rank) continue;
            ++screens;
            EXPECT_FALSE(s.monitor.empty()) << s.name;
            EXPECT_NE(s.eye, config::Eye::stereo) << s.name << ": one node an eye";
            const Image<Rgba8> image = blocks(s.size[0], s.size[1]);
            windows.present(s.name, image.view(), true);
            const auto shown = windows.shown(s.name);
            ASSERT_TRUE(shown) << s.name;
            ASSERT_EQ(shown->width(), 1280) << s.name << ": fullscreen at Xvfb's mode";
            ASSERT_EQ(shown->height(), 1024) << s.name;
            const double sx = 1280.0 / s.size[0], sy = 1024.0 / s.size[1];
            for (int by = 0; by < s.size[1] / 16; by += 7)
                for (int bx = 0; bx < s.size[0] / 16; bx += 7) {
                    const Rgba8 want = image.at(bx * 16 + 8, by * 16 + 8);
                    ASSERT_EQ(shown->at(int((bx * 16 + 8) * sx), int((by * 16 + 8) * sy)), want) << s.name << ", block " << bx << ", " << by;
                }
        }
        EXPECT_EQ(screens, 1u) << "rank " << node.rank;
        EXPECT_EQ(windows.windows(), screens) << "rank " << node.rank;
    }
}

TEST(WindowPresenter, FullscreenFillsTheMonitorAtItsOwnMode) {
    display_server();
    gl::WindowPresenter windows(windows_config({screen("wall", 1, 320, 256, "0")}, true), 1);
    const Image<Rgba8> image = blocks(320, 256);
    windows.present("wall", image.view(), true);
    const auto shown = windows.shown("wall");
    ASSERT_TRUE(shown);
    ASSERT_EQ(shown->width(), 1280);  // Xvfb's monitor, 4× the screen's image each way
    ASSERT_EQ(shown->height(), 1024);
    // Scaled 4×: a block's inside is its colour (its rim blends with the next block's).
    for (int by = 0; by < 256 / 16; ++by)
        for (int bx = 0; bx < 320 / 16; ++bx) {
            const Rgba8 want = image.at(bx * 16 + 8, by * 16 + 8);
            ASSERT_EQ(shown->at(bx * 64 + 32, by * 64 + 32), want) << "block " << bx << ", " << by;
        }
}

TEST(WindowPresenter, QuadBufferedStereoWhereTheDriverHasNoneIsShownSideBySide) {
    display_server();
    auto c = windows_config({screen("stereo", 1, 320, 240, "screen", config::Eye::stereo)}, false);
    c.display.stereo_mode = config::StereoMode::quad_buffer;
    gl::WindowPresenter windows(c, 1);
    ASSERT_EQ(windows.windows(), 1u);
    // The node's two eyes, side by side, each at the screen's size: side by side in a window twice as wide, or
    // each in its own buffer of a quad-buffered one (read back side by side): pixel for pixel either way.
    const Image<Rgba8> image = blocks(640, 240);
    windows.present("stereo", image.view(), true);
    const auto shown = windows.shown("stereo");
    ASSERT_TRUE(shown);
    ASSERT_EQ(shown->width(), 640);
    EXPECT_EQ(pixels_differing(*shown, image), 0u) << (windows.quad_buffered("stereo") ? "quad-buffered" : "side by side");
}

TEST(WindowPresenter, TwoScreensOfANodeAreTwoWindowsEachShowingItsOwnImage) {
    display_server();
    gl::WindowPresenter windows(windows_config({screen("left", 1, 200, 160, "screen"), screen("right", 1, 240, 120, "0")}, false), 1);
    ASSERT_EQ(windows.windows(), 2u);
    Image<Rgba8> left = blocks(200, 160), right = blocks(240, 120);
    right.at(0, 0) = Rgba8{255, 255, 255, 255};
    for (int tick = 0; tick < 3; ++tick) {
        left.at(1, 1) = Rgba8{std::uint8_t(tick), 9, 9, 255};
        windows.present("left", left.view(), true);
        windows.present("right", right.view(), true);
        EXPECT_EQ(pixels_differing(*windows.shown("left"), left), 0u) << "tick " << tick;
        EXPECT_EQ(pixels_differing(*windows.shown("right"), right), 0u) << "tick " << tick;
    }
    // One presenter a process: a second would end the first's windows.
    EXPECT_THROW(gl::WindowPresenter(windows_config({screen("left", 1, 200, 160, "screen")}, false), 1), std::logic_error);
}

TEST(WindowPresenter, AMonitorThatIsNotThereOrNoDisplayServerIsAClearError) {
    display_server();
    try {
        gl::WindowPresenter windows(windows_config({screen("left", 1, 320, 240, "DP-7")}, false), 1);
        FAIL() << "a window on a monitor that is not there";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no monitor 'DP-7'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("0 'screen'"), std::string::npos) << e.what();  // the ones there are
    }
    // No monitor named: no display server needed.
    struct Restore {
        std::string display = display_server().display();
        ~Restore() { ::setenv("DISPLAY", display.c_str(), 1); }
    } restore;
    ::unsetenv("DISPLAY");
    EXPECT_EQ(gl::WindowPresenter(windows_config({screen("left", 1, 320, 240, "")}, false), 1).windows(), 0u);
    try {
        gl::WindowPresenter windows(windows_config({screen("left", 1, 320, 240, "screen")}, false), 1);
        ADD_FAILURE() << "a window without a display server";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no display server"), std::string::npos) << e.what();
    }
}

TEST(WindowPresenter, TheGpuReprojectionAndTheWindowsTakeTurnsOnOneThread) {
    display_server();
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);  // EGL, headless
    gl::WindowPresenter windows(windows_config({screen("left", 1, 96, 96, "screen")}, false), 1);  // GLX, a window
    auto frame = std::make_shared<DecodedFrame>();
    DecodedView v;
    v.view.spec = test::camera(96, {0, 0, 0}, true);
    v.color = blocks(96, 96);
    v.depth = Image<float>(96, 96, test::depth_at(v.view.spec, 2.0));
    frame->views.push_back(std::move(v));
    const DecodedView* views[] = {&frame->views[0]};
    for (int tick = 0; tick < 3; ++tick) {
        Image<Rgba8> color(96, 96);
        Image<float> depth(96, 96);
        ReprojectionTarget target{color.view(), depth.view(), frame->views[0].view.spec};
        gpu.draw({frame, views, Splat::point, Rgba8{0, 0, 0, 255}, nullptr}, target);
        EXPECT_EQ(pixels_differing(color, frame->views[0].color), 0u) << "tick " << tick;  // the same pose: the view itself
        windows.present("left", color.view(), true);
        EXPECT_EQ(pixels_differing(*windows.shown("left"), color), 0u) << "tick " << tick;
    }
    EXPECT_EQ(gpu.views_uploaded(), 1u);
}
