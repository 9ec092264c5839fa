// reproject_bench: each display.reprojection method's error against its run
// time (issue: "error against run time"). The OpenFOAM motorbike close-up (under
// 5 % background, the hard case) is ray-cast at 1600² (the seeds' CAVE wall)
// with reversed depth, far/near 1e4; for each pose offset (translations of 1, 5
// and 20 cm along the eye's x, rotations of 1°, 5° and 15° about its y) the
// method reprojects that 2.5D image into the new pose and is judged against a
// ground truth ray-cast directly at the new pose: PSNR of the colour, the share
// of wrong pixels (a channel off by more than 24), the hole fraction; and its
// time per frame, min/median/max of `--repetitions`, on this machine's cores.
// `asis` is the image not reprojected at all: the error of doing nothing.
// `compositing`: what a display node does an eye a frame with `adaptive` and
// local content, timed alone: clear, reproject, draw the local layer (a panel
// through the surface at the view's centre, facing the eye, over the left half
// of the view, so half of it is in front of the remote's geometry and half
// behind), at views.scale 1 straight in the screen's image, as a
// node does; interleaved with
// `adaptive` alone. Not in it: a stereo screen's second eye (twice the time),
// the faces of a cube layout, decoding the next frame on the same cores. Every timed series starts after one untimed run (the buffers'
// first allocation). JSON on stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/cfd_input.hpp"
#include "common/math/camera.hpp"
#include "displaynode/reproject/local_layer.hpp"
#include "displaynode/reproject/reprojection.hpp"

using namespace hrr;
using Clock = std::chrono::steady_clock;

namespace {

struct Offset {
    std::string name;
    math::Mat4 eye_motion;  // applied in eye space: view' = eye_motion · view
};

std::vector<Offset> offsets(double metres_per_unit) {
    // "none": the control, the same pose rendered again; every method should be near-perfect there.
    std::vector<Offset> o{{"none", math::identity()}};
    for (double cm : {1.0, 5.0, 20.0}) o.push_back({"move " + std::to_string(int(cm)) + " cm", math::translation(-cm / 100 / metres_per_unit, 0, 0)});
    for (double deg : {1.0, 5.0, 15.0}) o.push_back({"turn " + std::to_string(int(deg)) + " deg", math::rotation_about({0, 0, 0}, {0, 1, 0}, deg)});
    return o;
}

struct Error {
    double psnr = 0, wrong = 0;
};

Error compare(ImageView<const Rgba8> got, ImageView<const Rgba8> truth) {
    double squared = 0;
    std::size_t wrong = 0;
    for (int y = 0; y < got.height; ++y)
        for (int x = 0; x < got.width; ++x) {
            const Rgba8 a = got.at(x, y), b = truth.at(x, y);
            const int d[3] = {a.r - b.r, a.g - b.g, a.b - b.b};
            squared += double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            wrong += std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) > 24;
        }
    const double pixels = double(got.width) * got.height;
    const double mse = squared / (3 * pixels);
    return {mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse), double(wrong) / pixels};
}

// The compositing row's local content (see the top of the file), in the room of the spec.
displaynode::LocalLayer local_content(const protocol::ViewSpec& spec, const displaynode::DecodedView& source) {
    const int w = source.depth.width(), h = source.depth.height();
    const float centre = source.depth.at(w / 2, h / 2);
    const auto back = math::inverse(math::multiply(spec.projection, spec.view));
    const auto view_to_room = math::inverse(spec.view);
    if (!back || !view_to_room) return {};
    const math::Vec4 room = math::transform(*back, {0.0, 0.0, double(centre), 1.0});  // depth range 0..1
    const math::Vec4 eye = math::transform(spec.view, {room[0] / room[3], room[1] / room[3], room[2] / room[3], 1.0});
    const double z = eye[2] / eye[3];
    const double half_w = std::abs(z) / math::at(spec.projection, 0, 0), half_h = std::abs(z) / math::at(spec.projection, 1, 1);
    displaynode::LocalLayer::Part panel{{}, {{0, 1, 2}, {0, 2, 3}}, Rgba8{200, 40, 160, 255}};
    for (auto [x, y] : {std::pair{-1.1 * half_w, -1.1 * half_h}, {0.0, -1.1 * half_h}, {0.0, 1.1 * half_h}, {-1.1 * half_w, 1.1 * half_h}}) {
        const math::Vec4 r = math::transform(*view_to_room, {x, y, z, 1.0});
        panel.vertices.push_back({r[0] / r[3], r[1] / r[3], r[2] / r[3]});
    }
    return displaynode::LocalLayer({panel});
}

std::string triple(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    char text[128];
    std::snprintf(text, sizeof text, "{\"min\": %.3f, \"median\": %.3f, \"max\": %.3f}", v.front(), v[v.size() / 2], v.back());
    return text;
}

}  // namespace

int main(int argc, char** argv) {
    int size = 1600, repetitions = 7;
    std::string only_method, only_offset;  // for profiling one row: --method adaptive --offset "move 1 cm"
    const auto usage = [] {
        std::fprintf(stderr, "usage: reproject_bench [--size N (16..8192, 1600)] [--repetitions N (1..1000, 7)] [--method NAME] [--offset NAME]\n"
                             "  --method, --offset: one row only, for profiling (e.g. --method adaptive --offset \"move 1 cm\")\n");
        return 2;
    };
    for (int i = 1; i < argc; i += 2) {
        const std::string a = argv[i];
        if (i + 1 >= argc) return usage();
        const std::string value = argv[i + 1];
        if (a == "--size") size = std::atoi(value.c_str());
        else if (a == "--repetitions") repetitions = std::atoi(value.c_str());
        else if (a == "--method") only_method = value;
        else if (a == "--offset") only_offset = value;
        else return usage();
    }
    if (size < 16 || size > 8192 || repetitions < 1 || repetitions > 1000) return usage();
    const auto scene = bench::CfdScene::load(bench::default_cfd_mesh());
    if (!scene) {
        std::fprintf(stderr, "reproject_bench: the motorbike mesh is not installed (apt-get install openfoam-examples)\n");
        return 1;
    }
    const auto convention = protocol::DepthConvention::reversed;
    const protocol::ViewSpec source_spec = scene->view_of(bench::closeup_camera(), size, convention, 1e4);
    displaynode::DecodedView source;
    source.view.spec = source_spec;
    source.color = Image<Rgba8>(size, size);
    source.depth = Image<float>(size, size);
    scene->render(source_spec, source.color.view(), source.depth.view());
    const Rgba8 background{26, 26, 38, 255};  // the renderer's (0.1, 0.1, 0.15)
    ThreadPool pool(0);
    displaynode::Reprojector reprojector(pool);
    // Filters in the JSON: a verdict on the target needs every offset at 1600² (bench/report_reproject.py).
    std::printf("{\"size\": %d, \"repetitions\": %d, \"threads\": %u, \"input\": \"motorbike close-up, reversed depth, far/near 1e4\",\n"
                " \"method_filter\": \"%s\", \"offset_filter\": \"%s\",\n \"runs\": [\n",
                size, repetitions, pool.parallelism(), only_method.c_str(), only_offset.c_str());
    bool first = true;
    std::vector<std::string> compositing;
    for (const Offset& offset : offsets(1.0)) {
        if (!only_offset.empty() && offset.name != only_offset) continue;
        protocol::ViewSpec target_spec = source_spec;
        target_spec.view = math::multiply(offset.eye_motion, source_spec.view);
        Image<Rgba8> truth(size, size);
        Image<float> truth_depth(size, size);
        scene->render(target_spec, truth.view(), truth_depth.view());
        for (const char* method : {"asis", "points", "adaptive", "mesh", "mesh-holes"}) {
            if (!only_method.empty() && only_method != method) continue;
            Image<Rgba8> color(size, size);
            Image<float> depth(size, size);
            displaynode::ReprojectionTarget target{color.view(), depth.view(), target_spec};
            std::vector<double> ms;
            displaynode::ReprojectionStats stats;
            for (int r = -1; r < repetitions; ++r) {  // -1: untimed, the buffers' first allocation
                const auto start = Clock::now();
                if (std::string(method) == "asis") {
                    std::copy_n(source.color.data(), source.color.size(), color.data());
                } else {
                    reprojector.reproject(source, target, *displaynode::splat_named(method), &stats, background);  // cleared as drawn
                }
                if (r >= 0) ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
            }
            const Error e = compare(color.view(), truth.view());
            const double holes = std::string(method) == "asis" ? 0.0 : displaynode::hole_fraction(depth.view(), convention);
            // Points and adaptive: the pixels a drawn point's splat covers (the overdraw); null for the others.
            const bool splats = std::string(method) == "points" || std::string(method) == "adaptive";
            const std::string per_point =
                splats && stats.drawn ? std::to_string(double(stats.pixels_written) / double(stats.drawn)) : std::string("null");
            std::printf("%s  {\"offset\": \"%s\", \"method\": \"%s\", \"ms\": %s, \"psnr_db\": %.2f, \"wrong_pixels\": %.4f, \"hole_fraction\": %.4f, "
                        "\"pixels_per_point\": %s}",
                        first ? "" : ",\n", offset.name.c_str(), method, triple(ms).c_str(), e.psnr, e.wrong, holes, per_point.c_str());
            first = false;
        }
        if (!only_method.empty() && only_method != "compositing") continue;
        Image<Rgba8> color(size, size);
        Image<float> depth(size, size);
        displaynode::ReprojectionTarget target{color.view(), depth.view(), target_spec};
        displaynode::LocalLayer local = local_content(target_spec, source);
        // Interleaved with `adaptive` alone, so that the difference is the compositing's, not a noisy minute's.
        std::vector<double> ms, alone;
        for (int r = -1; r < repetitions; ++r) {
            auto start = Clock::now();
            reprojector.reproject(source, target, displaynode::Splat::adaptive, nullptr, background);
            if (r >= 0) alone.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
            start = Clock::now();
            reprojector.reproject(source, target, displaynode::Splat::adaptive, nullptr, background);
            // A node at views.scale 1 reprojects straight into the screen's image (NodeAgent::reproject_eye): no copy.
            local.draw(target, pool);
            if (r >= 0) ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        }
        compositing.push_back("{\"offset\": \"" + offset.name + "\", \"local_triangles\": " + std::to_string(local.triangle_count()) +
                              ", \"adaptive_ms\": " + triple(alone) + ", \"ms\": " + triple(ms) + "}");
    }
    std::printf("\n],\n \"compositing\": [\n");
    for (std::size_t i = 0; i < compositing.size(); ++i) std::printf("%s  %s", i ? ",\n" : "", compositing[i].c_str());
    std::printf("\n]}\n");
    return 0;
}
