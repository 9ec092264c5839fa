// render_bench: the reference render server's frame path on this machine, for
// the seeds' test view (1440×1440) of the OpenFOAM motorbike: render (Embree
// ray casting + shading), encode (JPEG q90 4:4:4 + QUANT24+LZ4), and the
// whole frame as hrr-render-server produces it, in frames/s and MPix/s.
//
//   build/bin/render_bench --benchmark_out=bench/results/render_bench.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "bench/cfd_input.hpp"
#include "common/concurrency/thread_pool.hpp"
#include "common/math/camera.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "remote/server/scene_renderer.hpp"

using namespace hrr;

namespace {

constexpr int size = 1440;

struct Fixture {
    ThreadPool pool{0};
    std::unique_ptr<remote::SceneRenderer> scene;
    protocol::ViewSpec view;
    Image<Rgba8> color{size, size};
    Image<float> depth{size, size};
    std::string description;
    Fixture() {
        scene = remote::make_scene({}, pool, &description);
        const auto info = scene->scene_info();
        const math::Vec3 c = info.center;
        const double r = info.radius;
        view.width = view.height = size;
        view.view = math::look_at({c[0] - 1.6 * r, c[1] - 1.3 * r, c[2] + 0.7 * r}, c, {0, 0, 1});
        view.projection = math::perspective(40.0, 1.0, 0.01 * r, 100.0 * r);
    }
};

Fixture& fixture() {
    static Fixture f;
    return f;
}

void set_rate(benchmark::State& state) {
    state.counters["MPix/s"] = benchmark::Counter(double(size) * size / 1e6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["frames/s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Render(benchmark::State& state) {
    auto& f = fixture();
    int step = 0;
    for (auto _ : state) f.scene->render(f.view, step++ % 36, {}, {0.1f, 0.1f, 0.15f, 1}, f.color.view(), f.depth.view());
    set_rate(state);
}

void BM_RenderStill(benchmark::State& state) {
    auto& f = fixture();
    for (auto _ : state) f.scene->render(f.view, 0, {}, {0.1f, 0.1f, 0.15f, 1}, f.color.view(), f.depth.view());
    set_rate(state);
}

// What advancing the animation costs: a 1×1 view, so nearly all of it is moving the wheels.
void BM_AdvanceTimestep(benchmark::State& state) {
    auto& f = fixture();
    protocol::ViewSpec tiny = f.view;
    tiny.width = tiny.height = 1;
    int step = 0;
    for (auto _ : state) f.scene->render(tiny, step++ % 36, {}, {0.1f, 0.1f, 0.15f, 1}, f.color.view(), f.depth.view());
}

void BM_Encode(benchmark::State& state) {
    auto& f = fixture();
    f.scene->render(f.view, 0, {}, {0.1f, 0.1f, 0.15f, 1}, f.color.view(), f.depth.view());
    protocol::codec::FrameEncoder encoder(f.pool);
    protocol::CodecSettings s;
    s.color_codec = protocol::Codec::jpeg;
    s.depth_codec = protocol::Codec::quant24;
    s.depth_entropy = protocol::Entropy::lz4;
    s.tile_flags_allowed = protocol::tile_flag::background;
    encoder.set_settings(s);
    std::uint64_t id = 0;
    std::size_t bytes = 0;
    for (auto _ : state) {
        const auto tiles = encoder.encode_view(++id, f.view, f.color.view(), f.depth.view(), Rgba8{});
        bytes = 0;
        for (const auto& t : tiles) bytes += t.data.size();
    }
    set_rate(state);
    state.counters["bytes/frame"] = double(bytes);
}

}  // namespace

BENCHMARK(BM_Render)->Name("render|motorbike 1440x1440|Embree + Phong, wheels turning, all cores")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RenderStill)->Name("render|motorbike 1440x1440|Embree + Phong, one timestep, all cores")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_AdvanceTimestep)->Name("animate|motorbike|turn the wheels one timestep")->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Encode)->Name("encode|motorbike 1440x1440|JPEG q90 4:4:4 + QUANT24+LZ4, all cores")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(1);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("scene", fixture().description);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
