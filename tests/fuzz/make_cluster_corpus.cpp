// Writes fuzz_cluster_message's seed corpus: one valid message of every kind between the gateway and
// a display node, a tile of each layer among them.
//
//   build-fuzz/bin/make_cluster_corpus tests/fuzz/corpus/cluster_message
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/math/camera.hpp"
#include "protocol/cluster_messages.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr;
using namespace hrr::protocol;

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_cluster_corpus DIR\n");
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    int seeds = 0;
    auto write = [&](const std::string& name, const cluster::ClusterMessage& m) {
        ++seeds;
        const auto bytes = cluster::encode(m);
        std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    };
    const ViewSpec view = test::simple_view(0, 32, 32);
    write("frame_views", cluster::FrameViews{7, test::frame_for(7, 3, view, 1, 1), true});
    write("frame_views_cube", cluster::FrameViews{8, test::frame_for(8, 4, view, 1, 1), false});
    write("frame_views_keeps", cluster::FrameViews{9, test::frame_for(9, 5, view, 1, 1), true, 6});
    write("tile_color", cluster::FrameTile{7, test::raw_color_tile(7, 0, 0, 0, 32, 32)});
    Tile depth = test::raw_color_tile(7, 0, 0, 0, 8, 8);
    depth.layer = Layer::depth;
    depth.codec = Codec::f32;
    depth.raw_size = 8 * 8 * 4;
    depth.data.assign(depth.raw_size, 0);
    write("tile_depth", cluster::FrameTile{7, depth});
    write("frame_mark", cluster::FrameMark{7, 2});
    write("pose_tick", cluster::PoseTick{12, 123456789, math::identity(), 0.065, cluster::tick_flag::link_up | cluster::tick_flag::wand_tracked,
                                         math::translation(0, 0, 1.5), math::translation(0.2, 1.2, -0.3)});
    cluster::PoseTick with_menu{13, 123456790, math::identity(), 0.065, cluster::tick_flag::link_up};
    with_menu.menu = cluster::MenuShown{math::translation(0, 1.5, -0.5), "Timestep 1 of 4", {{"Play", false, false}, {"Show wheels", true, true}},
                                        1, std::array<double, 2>{0.01, -0.02}};
    write("pose_tick_menu", with_menu);
    write("stop", cluster::Stop{});
    write("node_stats", cluster::NodeStats{2, 59.8, 1200, 7, 3, 4.5, 0.02, 4, 31457280, 1});
    write("swapped", cluster::Swapped{2, 1234});
    write("screen_image", cluster::ScreenImage{2, "front", {0x89, 'P', 'N', 'G', 13, 10, 26, 10}});
    std::printf("%s: %d seeds\n", dir.c_str(), seeds);
    return 0;
}
