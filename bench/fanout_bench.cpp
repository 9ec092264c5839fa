// fanout_bench: the gateway's fan-out over real MPI ranks against raw MPI in
// the same run. Rank 0 is the gateway, ranks 1…N the nodes (mpirun -np N+1).
//   1. raw MPI: the same messages with MPI_Isend (8 in flight a node), round robin;
//   2. MpiFanout, forward mode: frames of tiles, each tile to one node (as the
//      `screens` layout routes), marks and pose ticks included;
//   3. latency: tile handed to the fan-out → the node has it, each tile
//      stamped with the sender's steady clock (one machine, one clock), with
//      tiles fed as a 1 Gbit/s link would deliver them (the seeds' LAN), so no
//      queue of the benchmark's own counts.
// Repeated `--repetitions` times, interleaved; min/median/max as JSON on stdout.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receiver.hpp"
#include "gateway/mpi_fanout.hpp"

using namespace hrr;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
    int frames = 20;
    int tiles_per_frame = 36;  // a 1536² view in 256² tiles
    int tile_size = 256;       // pixels a side: RGBA8, 256 KiB a tile
    int repetitions = 5;
};

std::uint64_t now_ns() { return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count()); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

// Raw MPI: the baseline the fan-out is judged against.
double raw_mpi_mb_per_s(const mpi::ClusterComms& comms, const Options& o, std::size_t bytes) {
    const int nodes = comms.size() - 1;
    const int messages = o.frames * o.tiles_per_frame;
    std::vector<std::uint8_t> buffer(bytes, 7);
    MPI_Barrier(MPI_COMM_WORLD);
    if (comms.rank() != 0) {
        const int mine = messages / nodes + (comms.rank() - 1 < messages % nodes ? 1 : 0);
        for (int i = 0; i < mine; ++i) MPI_Recv(buffer.data(), int(bytes), MPI_BYTE, 0, 5, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        MPI_Barrier(MPI_COMM_WORLD);
        return 0;
    }
    const auto start = Clock::now();
    std::vector<std::vector<MPI_Request>> in_flight(static_cast<std::size_t>(nodes));
    for (int i = 0; i < messages; ++i) {
        auto& window = in_flight[std::size_t(i % nodes)];
        if (window.size() >= 8) {
            MPI_Wait(&window.front(), MPI_STATUS_IGNORE);
            window.erase(window.begin());
        }
        MPI_Request r;
        MPI_Isend(buffer.data(), int(bytes), MPI_BYTE, 1 + i % nodes, 5, MPI_COMM_WORLD, &r);
        window.push_back(r);
    }
    for (auto& window : in_flight) MPI_Waitall(int(window.size()), window.data(), MPI_STATUSES_IGNORE);
    MPI_Barrier(MPI_COMM_WORLD);  // every node has all
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return double(messages) * double(bytes) / seconds / 1e6;
}

struct FanoutRun {
    double mb_per_s = 0;
    double tiles_per_s = 0;
    double latency_p50_ms = 0, latency_p99_ms = 0;
    std::uint64_t dropped = 0;
};

protocol::FrameBegin frame_views(std::uint64_t id, int nodes, const Options& o) {
    protocol::FrameBegin b;
    b.frame_id = id;
    b.request_id = id;
    const int cells = int(std::ceil(std::sqrt(double(o.tiles_per_frame) / nodes)));
    for (int n = 0; n < nodes; ++n) {
        protocol::ViewSpec v;
        v.view_id = std::uint16_t(n);
        v.width = v.height = std::uint16_t(cells * o.tile_size);
        b.views.push_back({v, {0, 0, 0, 1}, std::uint16_t(cells), std::uint16_t(cells)});
    }
    return b;
}

// The fan-out into the nodes; latencies (ms) come back from the nodes. With a link rate, tiles are
// fed as fast as such a link would deliver them, so latency is the gateway's own, not a queue's.
FanoutRun fanout(const mpi::ClusterComms& comms, const Options& o, double link_bytes_per_s = 0) {
    const int nodes = comms.size() - 1;
    FanoutRun run;
    MPI_Barrier(MPI_COMM_WORLD);
    if (comms.rank() != 0) {
        displaynode::Receiver receiver(comms);
        std::vector<double> latencies;
        while (true) {
            auto got = receiver.receive(std::chrono::milliseconds(100));
            auto* m = std::get_if<protocol::cluster::ClusterMessage>(&got);
            if (!m) continue;
            if (std::holds_alternative<protocol::cluster::Stop>(*m)) break;
            if (auto* t = std::get_if<protocol::cluster::FrameTile>(m)) {
                std::uint64_t sent = 0;
                std::memcpy(&sent, t->tile.data.data(), sizeof sent);
                latencies.push_back(double(now_ns() - sent) / 1e6);
            }
        }
        std::sort(latencies.begin(), latencies.end());
        double figures[2] = {latencies.empty() ? 0 : latencies[latencies.size() / 2],
                             latencies.empty() ? 0 : latencies[std::min(latencies.size() - 1, latencies.size() * 99 / 100)]};
        MPI_Gather(figures, 2, MPI_DOUBLE, nullptr, 0, MPI_DOUBLE, 0, MPI_COMM_WORLD);
        return run;
    }
    gateway::MpiFanout out(comms, std::size_t(o.frames) + 1);  // nothing dropped: every byte fed is a byte sent
    const std::size_t pixels = std::size_t(o.tile_size) * std::size_t(o.tile_size);
    std::uint64_t bytes = 0, tiles = 0;
    const auto start = Clock::now();
    std::thread feeder([&] {
        for (int f = 1; f <= o.frames; ++f) {
            const auto begin = frame_views(std::uint64_t(f), nodes, o);
            out.frame_begins(std::uint64_t(f), begin);
            for (int t = 0; t < o.tiles_per_frame; ++t) {
                const int node = t % nodes;
                const int cells = begin.views[0].tiles_x, cell = t / nodes;
                protocol::Tile tile;
                tile.frame_id = std::uint64_t(f);
                tile.view_id = std::uint16_t(node);
                tile.codec = protocol::Codec::rgba8;
                tile.x = std::uint16_t((cell % cells) * o.tile_size);
                tile.y = std::uint16_t((cell / cells) * o.tile_size);
                tile.w = tile.h = std::uint16_t(o.tile_size);
                tile.raw_size = std::uint32_t(pixels * 4);
                tile.data.assign(pixels * 4, 0x5a);
                const std::uint64_t stamp = now_ns();  // the tile is complete on the link now
                std::memcpy(tile.data.data(), &stamp, sizeof stamp);
                const int rank = node + 1;
                out.tile(std::uint64_t(f), tile, std::span<const int>(&rank, 1));
                if (link_bytes_per_s > 0)
                    std::this_thread::sleep_until(Clock::time_point(std::chrono::nanoseconds(stamp)) +
                                                  std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(double(tile.data.size()) / link_bytes_per_s)));
                bytes += tile.data.size();
                ++tiles;
            }
            out.frame_ends(std::uint64_t(f));
        }
        out.stop();
    });
    out.run(std::chrono::milliseconds(30000));
    feeder.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::vector<double> figures(std::size_t(2 * (nodes + 1)));
    double none[2] = {0, 0};
    MPI_Gather(none, 2, MPI_DOUBLE, figures.data(), 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    std::vector<double> p50, p99;
    for (int n = 1; n <= nodes; ++n) {
        p50.push_back(figures[std::size_t(2 * n)]);
        p99.push_back(figures[std::size_t(2 * n + 1)]);
    }
    std::uint64_t sent = 0;
    for (const auto& c : out.counters()) sent += c.bytes_sent;
    run.mb_per_s = double(sent) / seconds / 1e6;
    (void)bytes;
    run.tiles_per_s = double(tiles) / seconds;
    run.latency_p50_ms = median(p50);
    run.latency_p99_ms = *std::max_element(p99.begin(), p99.end());
    for (const auto& c : out.counters()) run.dropped += c.frames_dropped;
    return run;
}

std::string triple(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    char text[128];
    std::snprintf(text, sizeof text, "{\"min\": %.3f, \"median\": %.3f, \"max\": %.3f}", v.front(), v[v.size() / 2], v.back());
    return text;
}

}  // namespace

int main(int argc, char** argv) {
    mpi::MpiRuntime runtime(&argc, &argv);
    Options o;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        const int v = std::atoi(argv[i + 1]);
        if (a == "--frames") o.frames = v;
        else if (a == "--tiles") o.tiles_per_frame = v;
        else if (a == "--tile-size") o.tile_size = v;
        else if (a == "--repetitions") o.repetitions = v;
    }
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    const std::size_t tile_bytes = std::size_t(o.tile_size) * std::size_t(o.tile_size) * 4;
    std::vector<double> raw, ours, tiles_per_s, p50, p99;
    std::uint64_t dropped = 0;
    for (int r = 0; r < o.repetitions; ++r) {  // interleaved: a noisy moment hits both alike
        raw.push_back(raw_mpi_mb_per_s(comms, o, tile_bytes + 48));
        const FanoutRun f = fanout(comms, o);
        ours.push_back(f.mb_per_s);
        tiles_per_s.push_back(f.tiles_per_s);
        dropped += f.dropped;
        const FanoutRun paced = fanout(comms, o, 125e6);  // tiles as a 1 Gbit/s link delivers them
        p50.push_back(paced.latency_p50_ms);
        p99.push_back(paced.latency_p99_ms);
    }
    if (comms.rank() == 0) {
        std::vector<double> ratio;
        for (std::size_t i = 0; i < raw.size(); ++i) ratio.push_back(ours[i] / raw[i]);
        std::printf("{\"nodes\": %d, \"tile_bytes\": %zu, \"frames\": %d, \"tiles_per_frame\": %d, \"repetitions\": %d,\n"
                    " \"raw_mpi_mb_per_s\": %s,\n \"fanout_mb_per_s\": %s,\n \"fanout_tiles_per_s\": %s,\n \"ratio_to_raw\": %s,\n"
                    " \"latency_p50_ms\": %s,\n \"latency_p99_ms\": %s,\n \"frames_dropped\": %llu}\n",
                    comms.size() - 1, tile_bytes, o.frames, o.tiles_per_frame, o.repetitions, triple(raw).c_str(), triple(ours).c_str(),
                    triple(tiles_per_s).c_str(), triple(ratio).c_str(), triple(p50).c_str(), triple(p99).c_str(), (unsigned long long)dropped);
    }
    return 0;
}
