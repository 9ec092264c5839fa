// The reference for the static-pose test: each screen of a cluster config rendered directly by the
// reference renderer (the render server's scene and Embree ray caster, in this process), for the
// static head the gateway plans from, as a screen shows it: display.background where the remote
// image has no surface (CONFIG.md §2). One PNG a screen: what a lossless chain must present exactly.
//
// usage: render_reference CONFIG OUT_DIR
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/concurrency/thread_pool.hpp"
#include "common/config/config_loader.hpp"
#include "common/image/png_writer.hpp"
#include "views/head_pose.hpp"
#include "views/view_planner.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "remote/server/render_server.hpp"
#include "remote/server/scene_renderer.hpp"

using namespace hrr;

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: render_reference CONFIG OUT_DIR\n");
        return 2;
    }
    int code = 0;
    const auto config = config::load_or_report(argv[1], "render_reference", code);
    if (!config) return code;
    if (config->views.layout != config::Layout::screens) {
        std::fprintf(stderr, "render_reference: the reference is each screen's own view: views.layout must be 'screens'\n");
        return 2;
    }
    std::filesystem::create_directories(argv[2]);
    ThreadPool pool(0);
    auto scene = remote::make_renderer(remote::load_scene({}), pool);  // the server's default scene, as it loads it
    const std::array<float, 4> server_background = remote::ServerOptions{}.background;
    const auto c = config->display.background;
    const auto channel = [](double v) { return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
    const Rgba8 display_background{channel(c[0]), channel(c[1]), channel(c[2]), 255};
    config::ClusterConfig screens_only = *config;
    screens_only.views.guard_band = 0;  // what a screen shows, not the band the remote renders around it
    for (const views::PlannedView& v : views::plan_views(screens_only, views::static_head(config->tracking)).views) {
        Image<Rgba8> color(v.spec.width, v.spec.height);
        Image<float> depth(v.spec.width, v.spec.height);
        scene->render(v.spec, 0, {}, server_background, color.view(), depth.view());
        for (int y = 0; y < color.height(); ++y)
            for (int x = 0; x < color.width(); ++x)
                if (protocol::codec::is_background(depth.at(x, y), v.spec.depth_convention)) color.at(x, y) = display_background;
        const auto path = std::filesystem::path(argv[2]) / (config->screens[std::size_t(v.screen)].name + ".png");
        write_png(path, color.view());
        std::printf("%s: %dx%d\n", path.c_str(), color.width(), color.height());
    }
    return 0;
}
