// gl_reproject_bench: reprojection on the GPU (displaynode/gl/) at 1600² an eye, against the CPU reference
// for the same input: the motorbike close-up (reversed depth, far/near 1e4) ray-cast by EmbreeRenderer,
// the target moved 1 cm (the reprojection bench's pose offset). For each method, the time of an eye as a
// node with display.backend gl spends it at each tick (drawn from the frame's textures, the eye's colour
// and depth read back, glReadPixels waiting for the GPU), its jitter (p50, p99 over the repetitions), and
// the pixels that differ from the CPU's image; and the upload of a frame's view (20 MB, once a frame for
// all its eyes and ticks: copied into a mapped pixel buffer on the pool, then into the texture array) in MB/s.
// Then the first tick of each new frame as a node draws it (GlEyeReprojection, points): with the frame's view
// uploaded at that tick, and uploaded ahead on the upload thread as the frame completed (the time that
// takes beside it). On a machine without a GPU
// this is Mesa's llvmpipe on the CPU cores: the figures say what the path costs there, not what a GPU would.
// JSON on stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/cfd_input.hpp"
#include "common/math/camera.hpp"
#include "displaynode/reproject/gl/gl_eye_reprojection.hpp"
#include "displaynode/reproject/gl/gl_reprojector.hpp"
#include "displaynode/reproject/gl/headless_gl.hpp"
#include "displaynode/reproject/reprojection.hpp"

using namespace hrr;
using Clock = std::chrono::steady_clock;

namespace {

std::string figures(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))]; };
    char text[160];
    std::snprintf(text, sizeof text, "{\"min\": %.3f, \"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f}", v.front(), at(0.5), at(0.99), v.back());
    return text;
}

double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

}  // namespace

int main(int argc, char** argv) {
    int size = 1600, repetitions = 30;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--size") size = std::atoi(argv[i + 1]);
        else if (a == "--repetitions") repetitions = std::atoi(argv[i + 1]);
        else {
            std::fprintf(stderr, "usage: gl_reproject_bench [--size N (16..8192, 1600)] [--repetitions N (2..1000, 30)]\n");
            return 2;
        }
    }
    if (size < 16 || size > 8192 || repetitions < 2 || repetitions > 1000) {
        std::fprintf(stderr, "gl_reproject_bench: --size 16..8192, --repetitions 2..1000\n");
        return 2;
    }
    const auto scene = bench::CfdScene::load(bench::default_cfd_mesh());
    if (!scene) {
        std::fprintf(stderr, "gl_reproject_bench: the motorbike mesh is not installed (apt-get install openfoam-examples)\n");
        return 1;
    }
    displaynode::gl::HeadlessGl context;
    displaynode::gl::GlReprojector gpu;
    const protocol::ViewSpec source_spec = scene->view_of(bench::closeup_camera(), size, protocol::DepthConvention::reversed, 1e4);
    displaynode::DecodedView source;
    source.view.spec = source_spec;
    source.color = Image<Rgba8>(size, size);
    source.depth = Image<float>(size, size);
    scene->render(source_spec, source.color.view(), source.depth.view());
    protocol::ViewSpec target = source_spec;
    target.view = math::multiply(math::translation(-0.01, 0, 0), source_spec.view);  // 1 cm, as reproject_bench moves it
    const Rgba8 background{26, 26, 38, 255};
    ThreadPool pool(0);
    displaynode::Reprojector cpu(pool);

    std::vector<double> upload;
    const displaynode::DecodedView* views[] = {&source};
    for (int r = -2; r < repetitions; ++r) {  // two rounds unmeasured: the ring's two pixel buffers made and mapped
        const auto start = Clock::now();
        gpu.upload(views, &pool);  // as a node uploads a frame, once for all its eyes and ticks
        gpu.finish();
        if (r >= 0) upload.push_back(ms_since(start));
    }
    std::sort(upload.begin(), upload.end());
    const double bytes = double(size) * size * (sizeof(Rgba8) + sizeof(float));
    std::printf("{\"size\": %d, \"repetitions\": %d, \"renderer\": \"%s\", \"input\": \"motorbike close-up, reversed depth, far/near 1e4, "
                "the target moved 1 cm\",\n \"upload_ms\": %s, \"upload_mb_per_s\": %.0f,\n \"methods\": [\n",
                size, repetitions, context.renderer().c_str(), figures(upload).c_str(), bytes / (upload[upload.size() / 2] / 1e3) / 1e6);
    const std::pair<const char*, displaynode::Splat> methods[] = {{"points", displaynode::Splat::point},
                                                                   {"adaptive", displaynode::Splat::adaptive},
                                                                   {"mesh", displaynode::Splat::mesh},
                                                                   {"mesh-holes", displaynode::Splat::mesh_holes}};
    Image<Rgba8> color(size, size), cpu_color(size, size);
    Image<float> depth(size, size), cpu_depth(size, size);
    bool first = true;
    for (const auto& [name, splat] : methods) {
        std::vector<double> gpu_ms, cpu_ms;
        for (int r = -1; r < repetitions; ++r) {  // interleaved with the CPU's, so that both see the same minute
            auto start = Clock::now();
            gpu.begin(target, background);
            gpu.draw(0, splat);  // the view uploaded above
            gpu.read(color.view(), depth.view());
            if (r >= 0) gpu_ms.push_back(ms_since(start));
            start = Clock::now();
            displaynode::ReprojectionTarget t{cpu_color.view(), cpu_depth.view(), target};
            cpu.reproject(source, t, splat, nullptr, background);
            if (r >= 0) cpu_ms.push_back(ms_since(start));
        }
        std::size_t differ = 0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const Rgba8 a = color.at(x, y), b = cpu_color.at(x, y);
                const int d = std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
                const float a_depth = depth.at(x, y), b_depth = cpu_depth.at(x, y);
                differ += d > 2 || std::abs(a_depth - b_depth) > 1e-5f * std::max(std::abs(a_depth), std::abs(b_depth));
            }
        std::printf("%s  {\"method\": \"%s\", \"gpu_ms\": %s, \"cpu_ms\": %s, \"pixels_differing\": %zu, \"pixels\": %d}", first ? "" : ",\n", name,
                    figures(gpu_ms).c_str(), figures(cpu_ms).c_str(), differ, size * size);
        first = false;
    }
    std::printf("\n],\n");

    // New frames, as the node gets them: a frame of its own each (the view's copy made outside the timed part).
    displaynode::gl::GlEyeReprojection eye(pool);
    std::vector<double> at_eye, ahead, ahead_upload;
    std::uint64_t number = 0;
    for (int r = -1; r < repetitions; ++r)
        for (const bool upload_ahead : {false, true}) {
            auto frame = std::make_shared<displaynode::DecodedFrame>();
            frame->number = ++number;
            frame->views.push_back(source);
            const displaynode::DecodedView* own[] = {&frame->views[0]};
            if (upload_ahead) {
                const auto start = Clock::now();
                eye.prepare(frame);
                if (!eye.uploads_done_within(std::chrono::seconds(60))) {
                    std::fprintf(stderr, "gl_reproject_bench: an upload ahead took over 60 s\n");
                    return 1;
                }
                if (r >= 0) ahead_upload.push_back(ms_since(start));
            }
            const auto start = Clock::now();
            displaynode::ReprojectionTarget t{color.view(), depth.view(), target};
            eye.draw({frame, own, displaynode::Splat::point, background, nullptr}, t);
            if (r >= 0) (upload_ahead ? ahead : at_eye).push_back(ms_since(start));
        }
    std::printf(" \"new_frame_first_tick\": {\"method\": \"points\", \"uploaded_at_the_tick_ms\": %s, \"uploaded_ahead_ms\": %s, "
                "\"upload_ahead_ms\": %s, \"frames_uploaded_ahead\": %llu}\n}\n",
                figures(at_eye).c_str(), figures(ahead).c_str(), figures(ahead_upload).c_str(),
                static_cast<unsigned long long>(eye.uploads_ahead().uploaded));
    return 0;
}
