// fanout_bench: the gateway's fan-out over real MPI ranks against raw MPI in
// the same run. Rank 0 is the gateway, ranks 1…N the nodes (mpirun -np N+1).
//
// Input: a close-up of the OpenFOAM motorbike (under 5 % background, the hard
// case), 1536² in 256² tiles, encoded as the config's defaults do (JPEG q90
// 4:4:4 colour, QUANT24 + LZ4 depth): 72 tiles a frame, colour and depth of a
// tile position going to node (position mod N), as the `screens` layout routes
// whole views. Without the mesh, a synthetic sphere stands in (said in the JSON).
//   forward: the encoded tiles as the link hands them over (already in memory);
//   decode:  the gateway decodes each frame's tiles on its thread pool (as
//            GatewayCore does) and sends them raw; decoding is inside the timing;
//   raw MPI: one message of the same size per tile, MPI_Isend, 8 in flight a node,
//            from one buffer (in cache and in the TLB), and from the tiles'
//            own bytes into a buffer of its own, its size found by a probe:
//            the fan-out's pattern, raw, the least a fan-out of these tiles
//            does (forward mode); with --steps 1, the steps between the two,
//            each alone (RawMpi);
//   fed ahead (--fed-ahead 1): forward mode from queues filled before the
//            clock starts (Mode::forward_fed_ahead);
//   latency: forward mode fed as a 1 Gbit/s link delivers the tiles (the seeds'
//            LAN), tile handed to the fan-out → the node has it. The first 8
//            bytes of a tile's data carry the hand-over time (one machine, one
//            steady clock); the nodes check each tile's framing but decode no pixels.
// Repeated `--repetitions` times, interleaved; min/median/max as JSON on stdout,
// with whether the gateway's malloc asked for transparent huge pages (./run bench
// runs it both ways: MPI's single copy pins each page of what it sends).
#include <mpi.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_inputs.hpp"
#include "common/concurrency/thread_pool.hpp"
#include "common/memory/huge_pages.hpp"
#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receive/receiver.hpp"
#include "gateway/mpi_fanout.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "protocol/codec/raw_tile.hpp"
#if HRR_BENCH_HAVE_RENDERER
#include "bench/cfd_input.hpp"
#include "gateway/codec_settings.hpp"
#endif

using namespace hrr;
using Clock = std::chrono::steady_clock;
using protocol::Tile;

namespace {

struct Options {
    int frames = 100;  // about 40 ms of tiles a repetition: a run's start and its stop weigh little
    int size = 1536;  // the view: 6 × 6 tiles of 256²
    int repetitions = 5;
    int in_flight = 8;  // sends in flight a node (MpiFanout's default)
    bool decode = true;   // --decode 0: no decode mode (for profiling)
    bool latency = true;  // --latency 0: no paced run for the latency (for profiling)
    bool baselines = true;  // --baselines 0: the fan-out alone, no raw MPI (for profiling; no ratios)
    bool steps = false;     // --steps 1: raw MPI step by step from one buffer to the tiles into vectors (RawMpi)
    bool fed_ahead = false; // --fed-ahead 1: forward mode also fed before the clock starts (Mode::forward_fed_ahead)
};

struct Input {
    std::string name;
    protocol::FrameBegin begin;  // one view; the nodes get it as the frame's views
    std::vector<Tile> tiles;     // colour and depth of each tile position, encoded
};

std::uint64_t now_ns() { return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count()); }

Input make_input(const Options& o) {
    bench::BenchInput view;
#if HRR_BENCH_HAVE_RENDERER
    if (auto scene = bench::CfdScene::load(bench::default_cfd_mesh())) view = scene->render(bench::closeup_camera(), o.size);
#endif
    if (view.color.width() == 0) view = bench::sphere_input(o.size);
    protocol::ViewSpec spec;
    spec.view_id = 0;
    spec.width = spec.height = std::uint16_t(o.size);
    ThreadPool pool(1);
    protocol::codec::FrameEncoder encoder(pool);
    // The display system's codecs with every tile sent: the fan-out is timed on a frame that is all tiles.
    protocol::CodecSettings settings = gateway::display_codec_settings();
    settings.tile_flags_allowed = 0;
    encoder.set_settings(settings);
    Input in;
    in.name = view.name;
    in.tiles = encoder.encode_view(1, spec, view.color.view(), view.depth.view(), {0, 0, 0, 255});
    const auto grid = encoder.grid(spec);
    in.begin.views.push_back({spec, {0, 0, 0, 1}, grid.tiles_x, grid.tiles_y});
    return in;
}

// The node a tile goes to: its tile position's, so colour and depth of a position stay together.
int node_of(const Tile& t, int tile_size, int tiles_x, int nodes) { return 1 + (t.y / tile_size * tiles_x + t.x / tile_size) % nodes; }

// Raw MPI's sends: at most `window_size` in flight a node (the fan-out's allowance), the oldest waited for first.
void isend_in_window(std::vector<MPI_Request>& window, std::size_t window_size, const void* data, std::size_t size, int rank, int tag) {
    if (window.size() >= window_size) {
        MPI_Wait(&window.front(), MPI_STATUS_IGNORE);
        window.erase(window.begin());
    }
    MPI_Request r;
    MPI_Isend(data, int(size), MPI_BYTE, rank, tag, MPI_COMM_WORLD, &r);
    window.push_back(r);
}

// Raw MPI, one message a tile of the size the fan-out sends (its cluster head and its data): the
// baselines the fan-out is judged against, and the steps between them (--steps 1).
struct RawMpi {
    bool from_tiles = false;  // each message from its tile's own bytes, its head in the room before its data, as
                              // the fan-out sends it (every frame's tiles a copy of their own: 2 MB of distinct
                              // memory a frame, as the link hands them over); else from one buffer, the same
                              // 32 KB again and again, in cache and quickly pinned
    enum class Into { one_buffer, fresh_buffer, probed_fresh_buffer } into = Into::one_buffer;  // a node keeps each
                              // tile: a buffer allocated for it, its size known ahead or, as a node that is not
                              // told sizes ahead must, found by a probe
};

double raw_mpi_mb_per_s(const mpi::ClusterComms& comms, const Options& o, const Input& in, const std::vector<std::size_t>& sizes,
                        const std::vector<int>& ranks, RawMpi how) {
    const int nodes = comms.size() - 1;
    constexpr int data_tag = 5;
    MPI_Barrier(MPI_COMM_WORLD);
    if (comms.rank() != 0) {
        std::vector<std::uint8_t> one(*std::max_element(sizes.begin(), sizes.end()));
        for (int f = 0; f < o.frames; ++f)
            for (std::size_t i = 0; i < sizes.size(); ++i) {
                if (ranks[i] != comms.rank()) continue;
                const auto receive = [&](void* into) { MPI_Recv(into, int(sizes[i]), MPI_BYTE, 0, data_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE); };
                if (how.into == RawMpi::Into::one_buffer) receive(one.data());
                if (how.into == RawMpi::Into::fresh_buffer) receive(std::unique_ptr<std::uint8_t[]>(new std::uint8_t[sizes[i]]).get());
                if (how.into == RawMpi::Into::probed_fresh_buffer) {
                    MPI_Message message;
                    MPI_Status status;
                    MPI_Mprobe(0, data_tag, MPI_COMM_WORLD, &message, &status);
                    int count = 0;
                    MPI_Get_count(&status, MPI_BYTE, &count);
                    const std::unique_ptr<std::uint8_t[]> into(new std::uint8_t[std::size_t(count)]);
                    MPI_Mrecv(into.get(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
                }
            }
        MPI_Barrier(MPI_COMM_WORLD);
        return 0;
    }
    std::vector<std::uint8_t> one(*std::max_element(sizes.begin(), sizes.end()), 7);
    std::vector<std::vector<Tile>> frames(how.from_tiles ? std::size_t(o.frames) : 0, in.tiles);
    const auto from = [&](int f, std::size_t i) -> const void* {
        if (!how.from_tiles) return one.data();
        const auto& data = frames[std::size_t(f)][i].data;  // a flagged tile has no data, and no room: its head alone
        return data.empty() ? one.data() : data.room().last(protocol::cluster::tile_head_size).data();
    };
    std::uint64_t bytes = 0;
    const auto start = Clock::now();
    std::vector<std::vector<MPI_Request>> in_flight(static_cast<std::size_t>(nodes));
    for (int f = 0; f < o.frames; ++f)
        for (std::size_t i = 0; i < sizes.size(); ++i) {
            isend_in_window(in_flight[std::size_t(ranks[i] - 1)], std::size_t(o.in_flight), from(f, i), sizes[i], ranks[i], data_tag);
            bytes += sizes[i];
        }
    for (auto& window : in_flight) MPI_Waitall(int(window.size()), window.data(), MPI_STATUSES_IGNORE);
    MPI_Barrier(MPI_COMM_WORLD);  // every node has all
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return double(bytes) / seconds / 1e6;
}

// forward_fed_ahead: forward mode from queues that hold every frame before the clock starts, as raw MPI's
// data are there before its clock starts: the fan-out's MPI thread and the nodes alone, without the feeding
// thread (the link's stand-in) that on 2 cores takes its turns on their cores.
enum class Mode { forward, forward_fed_ahead, decode };

struct FanoutRun {
    double mb_per_s = 0;
    double tiles_per_s = 0;
    double latency_p50_ms = 0, latency_p99_ms = 0;
    std::uint64_t dropped = 0;
    std::uint64_t bytes = 0;  // handed to MPI, per repetition
};

// A node: receives until Stop, then reports its latencies' p50 and p99 (ms) to rank 0.
void node(const mpi::ClusterComms& comms) {
    displaynode::Receiver receiver(comms);
    std::vector<double> latencies;
    while (true) {
        auto got = receiver.receive(std::chrono::milliseconds(100));
        if (auto* error = std::get_if<protocol::ProtocolError>(&got)) std::fprintf(stderr, "node %d: %s\n", comms.rank(), error->text.c_str());
        auto* m = std::get_if<protocol::cluster::ClusterMessage>(&got);
        if (!m) continue;
        if (std::holds_alternative<protocol::cluster::Stop>(*m)) break;
        if (auto* t = std::get_if<protocol::cluster::FrameTile>(m); t && t->tile.data.size() >= 8) {
            std::uint64_t sent = 0;
            std::memcpy(&sent, t->tile.data.data(), sizeof sent);
            latencies.push_back(double(now_ns() - sent) / 1e6);
        }
    }
    std::sort(latencies.begin(), latencies.end());
    double figures[2] = {latencies.empty() ? 0 : latencies[latencies.size() / 2],
                         latencies.empty() ? 0 : latencies[std::min(latencies.size() - 1, latencies.size() * 99 / 100)]};
    MPI_Gather(figures, 2, MPI_DOUBLE, nullptr, 0, MPI_DOUBLE, 0, MPI_COMM_WORLD);
}

// The fan-out into the nodes. With a link rate, tiles are fed as fast as such a link delivers them,
// so the latency is the gateway's own, not a queue's.
FanoutRun fanout(const mpi::ClusterComms& comms, const Options& o, const Input& in, Mode mode, ThreadPool& pool, double link_bytes_per_s = 0) {
    const int nodes = comms.size() - 1;
    FanoutRun run;
    MPI_Barrier(MPI_COMM_WORLD);
    if (comms.rank() != 0) {
        node(comms);
        return run;
    }
    const auto& view = in.begin.views[0];
    const int tile_size = (view.spec.width + view.tiles_x - 1) / view.tiles_x;
    // Each frame's tiles exist before the clock starts: the link has them in memory when it hands them over.
    std::vector<std::vector<Tile>> frames(std::size_t(o.frames), in.tiles);
    for (int f = 0; f < o.frames; ++f)
        for (Tile& t : frames[std::size_t(f)]) t.frame_id = std::uint64_t(f + 1);
    gateway::MpiFanout out(comms, std::size_t(o.frames) + 1, std::size_t(o.in_flight));  // nothing dropped: every tile fed is a tile sent
    std::uint64_t tiles = 0;
    auto start = Clock::now();
    std::thread feeder([&] {
        for (int f = 1; f <= o.frames; ++f) {
            auto begin = in.begin;
            begin.frame_id = begin.request_id = std::uint64_t(f);
            out.frame_begins(std::uint64_t(f), begin, true);
            auto& frame = frames[std::size_t(f - 1)];
            if (mode == Mode::decode)  // as GatewayCore::decode_held_tiles: the frame's tiles on the pool, then passed on
                pool.parallel_for(frame.size(), [&](std::size_t i) { (void)protocol::codec::make_raw(frame[i], view.spec.depth_convention); });
            for (Tile& tile : frame) {
                const int rank = node_of(tile, tile_size, view.tiles_x, nodes);
                const std::uint64_t stamp = now_ns();  // the tile is complete on the link now
                if (tile.data.size() >= 8) std::memcpy(tile.data.data(), &stamp, sizeof stamp);
                const std::size_t size = tile.data.size();
                out.tile(std::uint64_t(f), std::make_shared<const Tile>(std::move(tile)), std::span<const int>(&rank, 1));
                if (link_bytes_per_s > 0)
                    std::this_thread::sleep_until(Clock::time_point(std::chrono::nanoseconds(stamp)) +
                                                  std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(double(size) / link_bytes_per_s)));
                ++tiles;
            }
            out.frame_ends(std::uint64_t(f));
        }
        out.stop();
    });
    if (mode == Mode::forward_fed_ahead) {
        feeder.join();
        start = Clock::now();
    }
    out.run(std::chrono::milliseconds(30000));
    if (feeder.joinable()) feeder.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::vector<double> figures(std::size_t(2 * (nodes + 1)));
    double none[2] = {0, 0};
    MPI_Gather(none, 2, MPI_DOUBLE, figures.data(), 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    std::vector<double> p50, p99;
    for (int n = 1; n <= nodes; ++n) {
        p50.push_back(figures[std::size_t(2 * n)]);
        p99.push_back(figures[std::size_t(2 * n + 1)]);
    }
    std::sort(p50.begin(), p50.end());
    for (const auto& c : out.counters()) {
        run.bytes += c.bytes_sent;
        run.dropped += c.frames_dropped;
    }
    run.mb_per_s = double(run.bytes) / seconds / 1e6;
    run.tiles_per_s = double(tiles) / seconds;
    run.latency_p50_ms = p50[p50.size() / 2];
    run.latency_p99_ms = *std::max_element(p99.begin(), p99.end());
    return run;
}

std::string triple(std::vector<double> v) {
    if (v.empty()) return "null";
    std::sort(v.begin(), v.end());
    char text[128];
    std::snprintf(text, sizeof text, "{\"min\": %.3f, \"median\": %.3f, \"max\": %.3f}", v.front(), v[v.size() / 2], v.back());
    return text;
}

struct Series {
    std::vector<double> raw, ours, tiles_per_s, ratio;
    std::uint64_t dropped = 0, bytes_per_frame = 0;
    void add(std::optional<double> raw_mb, const FanoutRun& f, int frames) {
        if (raw_mb) {
            raw.push_back(*raw_mb);
            ratio.push_back(*raw_mb > 0 ? f.mb_per_s / *raw_mb : 0);
        }
        ours.push_back(f.mb_per_s);
        tiles_per_s.push_back(f.tiles_per_s);
        dropped += f.dropped;
        bytes_per_frame = f.bytes / std::uint64_t(frames);
    }
    std::string json() const {
        if (ours.empty()) return "null";
        return "{\"raw_mpi_mb_per_s\": " + triple(raw) + ", \"fanout_mb_per_s\": " + triple(ours) + ", \"fanout_tiles_per_s\": " +
               triple(tiles_per_s) + ", \"ratio_to_raw\": " + triple(ratio) + ", \"bytes_per_frame\": " + std::to_string(bytes_per_frame) +
               ", \"frames_dropped\": " + std::to_string(dropped) + "}";
    }
};

}  // namespace

int main(int argc, char** argv) {
    mpi::MpiRuntime runtime(&argc, &argv);
    spdlog::set_level(spdlog::level::warn);  // stdout is the JSON: the fan-out's stop line would break it
    Options o;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        const int v = std::atoi(argv[i + 1]);
        if (a == "--frames") o.frames = v;
        else if (a == "--size") o.size = v;
        else if (a == "--repetitions") o.repetitions = v;
        else if (a == "--in-flight") o.in_flight = v;
        else if (a == "--decode") o.decode = v != 0;
        else if (a == "--latency") o.latency = v != 0;
        else if (a == "--baselines") o.baselines = v != 0;
        else if (a == "--steps") o.steps = v != 0;
        else if (a == "--fed-ahead") o.fed_ahead = v != 0;
    }
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    const int nodes = comms.size() - 1;
    // Every rank knows each tile's size and node (for raw MPI's receive counts); only rank 0 renders.
    Input in = comms.rank() == 0 ? make_input(o) : Input{};
    std::vector<std::size_t> forward_sizes, decode_sizes;
    std::vector<int> ranks;
    if (comms.rank() == 0) {
        const auto& view = in.begin.views[0];
        const int tile_size = (view.spec.width + view.tiles_x - 1) / view.tiles_x;
        for (const Tile& t : in.tiles) {
            forward_sizes.push_back(protocol::cluster::tile_head_size + t.data.size());
            Tile raw = t;
            (void)protocol::codec::make_raw(raw, view.spec.depth_convention);
            decode_sizes.push_back(protocol::cluster::tile_head_size + raw.data.size());
            ranks.push_back(node_of(t, tile_size, view.tiles_x, nodes));
        }
    }
    int count = int(ranks.size());
    MPI_Bcast(&count, 1, MPI_INT, 0, MPI_COMM_WORLD);
    forward_sizes.resize(std::size_t(count));
    decode_sizes.resize(std::size_t(count));
    ranks.resize(std::size_t(count));
    MPI_Bcast(forward_sizes.data(), count, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    MPI_Bcast(decode_sizes.data(), count, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    MPI_Bcast(ranks.data(), count, MPI_INT, 0, MPI_COMM_WORLD);

    ThreadPool pool(0);  // the gateway's decode pool: every core
    Series forward, forward_fed_ahead, decode;
    std::vector<double> p50, p99;
    using Into = RawMpi::Into;
    const auto raw = [&](const std::vector<std::size_t>& sizes, RawMpi how) { return raw_mpi_mb_per_s(comms, o, in, sizes, ranks, how); };
    const RawMpi from_tiles_as_the_fanout_sends{true, Into::probed_fresh_buffer};
    // From raw MPI's best case to what the fan-out does, a step at a time: where the gap to it goes.
    struct Step {
        const char* name;
        RawMpi how;
        std::vector<double> mb_per_s;
    };
    std::vector<Step> steps;
    if (o.steps)
        // Between the two baselines below (one buffer; from the tiles as the fan-out sends them), which are its ends.
        steps = {{"from_tiles_into_one_buffer", {true, Into::one_buffer}, {}}, {"from_tiles_into_fresh_buffers", {true, Into::fresh_buffer}, {}}};
    std::vector<double> from_tiles, from_tiles_ratio;
    for (int r = 0; r < o.repetitions; ++r) {  // interleaved: a noisy moment hits every series alike
        for (Step& step : steps) step.mb_per_s.push_back(raw(forward_sizes, step.how));
        const auto baseline = [&](const std::vector<std::size_t>& sizes) { return o.baselines ? std::optional(raw(sizes, {})) : std::nullopt; };
        if (o.baselines) from_tiles.push_back(raw(forward_sizes, from_tiles_as_the_fanout_sends));
        const std::optional<double> raw_forward = baseline(forward_sizes);
        const FanoutRun forwarded = fanout(comms, o, in, Mode::forward, pool);
        forward.add(raw_forward, forwarded, o.frames);
        if (o.baselines) from_tiles_ratio.push_back(from_tiles.back() > 0 ? forwarded.mb_per_s / from_tiles.back() : 0);
        if (o.fed_ahead) forward_fed_ahead.add(raw_forward, fanout(comms, o, in, Mode::forward_fed_ahead, pool), o.frames);
        if (o.decode) {
            const std::optional<double> raw_decode = baseline(decode_sizes);
            decode.add(raw_decode, fanout(comms, o, in, Mode::decode, pool), o.frames);
        }
        if (!o.latency) continue;
        const FanoutRun paced = fanout(comms, o, in, Mode::forward, pool, 125e6);  // tiles as a 1 Gbit/s link delivers them
        p50.push_back(paced.latency_p50_ms);
        p99.push_back(paced.latency_p99_ms);
    }
    std::string steps_json = "null";
    if (!steps.empty()) {
        steps_json = "{";
        for (const Step& step : steps) steps_json += std::string(steps_json.size() > 1 ? ", " : "") + "\"" + step.name + "\": " + triple(step.mb_per_s);
        steps_json += "}";
    }
    // huge_pages: rank 0's, the gateway's (the pages that MPI's single copy pins are the sender's).
    if (comms.rank() == 0)
        std::printf("{\"nodes\": %d, \"huge_pages\": \"%s\", \"input\": \"%s\", \"view\": %d, \"tiles_per_frame\": %d, \"frames\": %d, \"repetitions\": %d,\n"
                    " \"forward\": %s,\n \"forward_fed_ahead\": %s,\n \"raw_mpi_from_tiles_mb_per_s\": %s, \"forward_ratio_to_raw_from_tiles\": %s,\n"
                    " \"decode\": %s,\n \"latency_p50_ms\": %s,\n \"latency_p99_ms\": %s,\n \"raw_mpi_steps_mb_per_s\": %s}\n",
                    nodes, memory::to_string(memory::malloc_huge_pages()), in.name.c_str(), o.size, count, o.frames, o.repetitions,
                    forward.json().c_str(), forward_fed_ahead.json().c_str(), triple(from_tiles).c_str(), triple(from_tiles_ratio).c_str(), decode.json().c_str(),
                    triple(p50).c_str(), triple(p99).c_str(), steps_json.c_str());
    return 0;
}
