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
#include "gateway/codec_settings.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "remote/server/render_server.hpp"
#include "remote/server/scene_renderer.hpp"
#include "protocol/endpoint.hpp"
#include <boost/asio/executor_work_guard.hpp>
#include <condition_variable>
#include <mutex>
#include <thread>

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

// What a display system asks for (gateway::display_codec_settings), but every frame coded whole: the encode
// bench codes one image again and again, and the frame path's motorbike turns only its wheels, so most
// tiles would go UNCHANGED and the figures would time the comparison, not the codecs.
protocol::CodecSettings display_settings() {
    protocol::CodecSettings s = gateway::display_codec_settings();
    s.tile_flags_allowed &= std::uint8_t(~protocol::tile_flag::unchanged);
    return s;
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

// The remote's clip_plane (PROTOCOL.md PARAMETER) through the bike's centre, its normal toward the camera:
// the near half cut away, so every ray that met it goes on to what lies behind. And (`beyond`) a plane
// beyond the whole bike that cuts nothing: the same image as no plane, so its time less no plane's is
// what trimming every ray's interval costs.
void BM_RenderCut(benchmark::State& state, bool beyond) {
    auto& f = fixture();
    const auto info = f.scene->scene_info();
    std::optional<std::uint16_t> id;
    for (const auto& p : info.parameters)
        if (p.name == "clip_plane") id = p.parameter_id;
    if (!id) {
        state.SkipWithError("the scene offers no clip_plane");
        return;
    }
    const math::Vec3 c = info.center, toward_camera = math::unit({-1.6, -1.3, 0.7});
    const double d = -(toward_camera[0] * c[0] + toward_camera[1] * c[1] + toward_camera[2] * c[2]) - (beyond ? 2 * info.radius : 0.0);
    f.scene->set_parameter(*id, {toward_camera[0], toward_camera[1], toward_camera[2], d});
    for (auto _ : state) f.scene->render(f.view, 0, {}, {0.1f, 0.1f, 0.15f, 1}, f.color.view(), f.depth.view());
    f.scene->set_parameter(*id, {0, 0, 0, 0});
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
    encoder.set_settings(display_settings());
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

// The whole frame path over loopback TCP: hrr-render-server's pipeline renders
// one request while it encodes and sends the previous; the client keeps two
// requests in flight, as a gateway would, and the wheels turn every frame.
void BM_EndToEnd(benchmark::State& state) {
    auto& f = fixture();
    boost::asio::io_context io;
    auto guard = boost::asio::make_work_guard(io);
    remote::RenderServer server(*f.scene, remote::ServerOptions{});
    auto listener = std::make_shared<protocol::Listener>(io, protocol::HostPort{"127.0.0.1", 0},
                                                         [&](boost::asio::ip::tcp::socket s) { server.serve(std::move(s), true, nullptr); });
    listener->start();
    std::thread io_thread([&] { io.run(); });

    std::mutex mutex;
    std::condition_variable frame_done;
    std::uint64_t frames = 0, next_request = 0, bytes = 0;
    double latency_ms = 0, render_ms = 0, encode_ms = 0;
    const auto now_ns = [] {
        return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
    };
    boost::asio::ip::tcp::socket socket(io);
    socket.connect({boost::asio::ip::make_address("127.0.0.1"), listener->port()});
    protocol::SessionOptions o;
    o.hello = protocol::Hello{protocol::Role::client, 1, 1, protocol::all_codecs_mask, protocol::default_max_payload, "render_bench"};
    o.ping_interval = std::chrono::milliseconds(0);
    auto session = protocol::Session::create(std::move(socket), nullptr, false, o);
    auto request = [&](protocol::Session& s) {
        protocol::ViewRequest r{++next_request, now_ns(), std::int32_t(next_request % 36), {f.view}};
        s.send(std::move(r));
    };
    std::uint64_t frame_client_time = 0;
    session->on_message([&](protocol::Session& s, protocol::Message&& m) {
        if (std::holds_alternative<protocol::Hello>(m)) {
            s.send(display_settings());
            request(s);
            request(s);
        } else if (auto* b = std::get_if<protocol::FrameBegin>(&m)) {
            frame_client_time = b->client_time_ns;
        } else if (auto* t = std::get_if<protocol::Tile>(&m)) {
            std::lock_guard lock(mutex);
            bytes += t->data.size();
        } else if (auto* e = std::get_if<protocol::FrameEnd>(&m)) {
            request(s);
            std::lock_guard lock(mutex);
            ++frames;
            latency_ms += double(now_ns() - frame_client_time) / 1e6;
            render_ms += e->render_ms;
            encode_ms += e->encode_ms;
            frame_done.notify_all();
        }
    });
    session->start();
    {
        std::unique_lock lock(mutex);
        frame_done.wait_for(lock, std::chrono::seconds(30), [&] { return frames >= 2; });  // warm up
        frames = 0;
        bytes = 0;
        latency_ms = render_ms = encode_ms = 0;
    }
    for (auto _ : state) {
        std::unique_lock lock(mutex);
        const auto wanted = frames + 1;
        if (!frame_done.wait_for(lock, std::chrono::seconds(30), [&] { return frames >= wanted; })) {
            state.SkipWithError("no frame within 30 s");
            break;
        }
    }
    {
        std::lock_guard lock(mutex);
        const double n = double(std::max<std::uint64_t>(1, frames));
        state.counters["latency_ms"] = latency_ms / n;
        state.counters["render_ms"] = render_ms / n;
        state.counters["encode_ms"] = encode_ms / n;
        state.counters["bytes/frame"] = double(bytes) / n;
    }
    set_rate(state);
    session->close();
    server.stop();
    boost::asio::post(io, [&] { listener->stop(); });
    guard.reset();
    io.stop();
    io_thread.join();
}

}  // namespace

BENCHMARK(BM_EndToEnd)->Name("frame path|motorbike 1440x1440|render + JPEG q90 4:4:4 + QUANT24+LZ4 + send over loopback, wheels turning")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(3);
BENCHMARK(BM_Render)->Name("render|motorbike 1440x1440|Embree + Phong, wheels turning, all cores")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RenderStill)->Name("render|motorbike 1440x1440|Embree + Phong, one timestep, all cores")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK_CAPTURE(BM_RenderCut, half, false)->Name("render|motorbike 1440x1440|one timestep, clip_plane through the centre cutting the near half away")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK_CAPTURE(BM_RenderCut, nothing, true)->Name("render|motorbike 1440x1440|one timestep, clip_plane beyond the bike cutting nothing")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_AdvanceTimestep)->Name("animate|motorbike|turn the wheels one timestep")->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Encode)->Name("encode|motorbike 1440x1440|JPEG q90 4:4:4 + QUANT24+LZ4, all cores")->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(1);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("scene", fixture().description);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
