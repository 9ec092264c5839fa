// hrr-displaynode: world ranks 1…N of the display cluster's MPI job (CONFIG.md §1).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <memory>
#include <cstdio>
#include <string>

#include "common/cli/args.hpp"
#include "common/cli/log_level.hpp"
#include "common/config/config_loader.hpp"
#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receive/mpi_node_link.hpp"
#include "displaynode/store/mpi_swap_barrier.hpp"
#include "displaynode/node_agent.hpp"
#if HRR_HAVE_GL
#include "displaynode/reproject/gl/gl_eye_reprojection.hpp"
#endif
#if HRR_HAVE_WINDOWS
#include "displaynode/present/window_presenter.hpp"
#endif

using namespace hrr;

namespace {

const char* usage_text =
    "usage: hrr-displaynode --config FILE [--log-level LEVEL]   (as world ranks 1…N of the display cluster's mpirun)\n"
    "  --config FILE       the cluster's JSON config (docs/configuration.md), the same file the gateway reads;\n"
    "                      an invalid one is refused with the same lines as hrr-gateway --check-config\n"
    "  --log-level LEVEL   trace, debug, info (default), warn, error\n"
    "  -h, --help          this text\n"
    "Started as: mpirun -n 1 hrr-gateway --config F : -n N hrr-displaynode --config F\n"
    "It stops when the gateway says so (SIGTERM to rank 0), writing <display.snapshot_dir>/<screen>.png.\n"
    "SIGTERM or SIGINT to a node itself: it stops within 5 s, with its snapshots, if the gateway has not stopped it first.\n";

std::atomic<bool> signalled{false};
void on_signal(int) { signalled = true; }

// display.backend: `offscreen` reprojects on the CPU; `gl` on the GPU, in a headless OpenGL context (throws,
// with the reason, where this node has none, or was built without OpenGL).
std::unique_ptr<displaynode::EyeReprojection> eye_reprojection(const config::ClusterConfig& c, ThreadPool& pool, int rank) {
    if (c.display.backend != config::Backend::gl) return std::make_unique<displaynode::CpuEyeReprojection>(pool);
#if HRR_HAVE_GL
    auto gl = std::make_unique<displaynode::gl::GlEyeReprojection>(pool);
    spdlog::info("rank {}: reprojecting on the GPU: {}", rank, gl->renderer());
    return gl;
#else
    (void)rank;
    throw std::runtime_error(
        "display.backend 'gl': this hrr-displaynode was built without OpenGL (apt-get install libgl-dev libegl-dev libopengl-dev, and build again)");
#endif
}

// display.backend `gl`: the screens of this node that name a monitor, in windows (none where none does).
std::unique_ptr<displaynode::Presenter> window_presenter(const config::ClusterConfig& c, int rank) {
    const config::ScreenConfig* named = nullptr;
    for (const auto& s : c.screens)
        if (s.node == rank && !s.monitor.empty()) named = &s;
    if (!named) return nullptr;
    if (c.display.backend != config::Backend::gl) {
        spdlog::warn("rank {}: screen '{}' names monitor '{}': windows are display.backend 'gl''s; 'offscreen' shows none", rank, named->name,
                     named->monitor);
        return nullptr;
    }
#if HRR_HAVE_WINDOWS
    return std::make_unique<displaynode::gl::WindowPresenter>(c, rank);
#else
    throw std::runtime_error("screen '" + named->name + "' names monitor '" + named->monitor +
                             "': this hrr-displaynode was built without GLFW (apt-get install libglfw3-dev, and build again)");
#endif
}

}  // namespace

int main(int argc, char** argv) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("hrr-displaynode"));
    spdlog::set_pattern(std::getenv("JOURNAL_STREAM") ? "[%l] %v" : "[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
    std::string config_file;
    try {
        Args args(argc, argv);
        while (args.next()) {
            const std::string& a = args.flag();
            if (a == "--config") config_file = args.value();
            else if (a == "--log-level") spdlog::set_level(log_level(args.value()));
            else if (a == "-h" || a == "--help") {
                std::fputs(usage_text, stdout);
                return 0;
            } else throw std::invalid_argument("unknown option '" + a + "'");
        }
        if (config_file.empty()) throw std::invalid_argument("--config FILE is required");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-displaynode: %s\n%s", e.what(), usage_text);
        return 2;
    }
    int exit_code = 0;
    // CONFIG.md §3a: a node loads its meshes; the token and the keys are rank 0's alone.
    const auto c = config::load_or_report(config_file, "hrr-displaynode", exit_code, config::NamedFiles::meshes_only);
    if (!c) return exit_code;
    try {
        mpi::MpiRuntime runtime(&argc, &argv);
        mpi::ClusterComms comms(MPI_COMM_WORLD);
        if (comms.rank() == mpi::gateway_rank) throw std::runtime_error("hrr-displaynode runs on world ranks 1…N; rank 0 is hrr-gateway");
        if (comms.size() - 1 != int(c->nodes.size()))
            throw std::runtime_error("the config lists " + std::to_string(c->nodes.size()) + " display nodes, the MPI job has " +
                                     std::to_string(comms.size() - 1));
        std::signal(SIGTERM, on_signal);
        std::signal(SIGINT, on_signal);
        int result = 0;
        {
            displaynode::MpiSwapBarrier barrier(comms.display_nodes());
            displaynode::MpiNodeLink link(comms);
            displaynode::OffscreenPresenter presenter;
            ThreadPool pool(0);
            const auto reprojection = eye_reprojection(*c, pool, comms.rank());
            const auto windows = window_presenter(*c, comms.rank());
            displaynode::PresenterList presenters(windows ? std::vector<displaynode::Presenter*>{&presenter, windows.get()}
                                                          : std::vector<displaynode::Presenter*>{&presenter});
            displaynode::NodeAgent agent(*c, comms.rank(), link, barrier, presenters, pool, *reprojection);
            agent.run(std::chrono::seconds(30), &signalled);
            // Every node stops after the same ticks: the barrier's last rounds finish before MPI does.
            if (!barrier.finish(std::chrono::seconds(2))) spdlog::warn("rank {}: the swap barrier's last rounds did not finish", comms.rank());
            const auto& f = agent.figures();
            try {
                for (const auto& path : presenter.write_snapshots(c->display.snapshot_dir)) spdlog::info("rank {}: snapshot {}", comms.rank(), path.string());
            } catch (const std::exception& e) {
                spdlog::error("rank {}: {}", comms.rank(), e.what());
                result = 1;
            }
            spdlog::info("rank {}: stopped after {} swaps ({} late, {} of an unchanged image, {} round(s) of images for the status page), "
                         "presenting frame {}",
                         comms.rank(), f.swaps, f.late_swaps, f.redraws_skipped, f.image_rounds, f.presented_frame);
            if (const std::string done = reprojection->summary(); !done.empty()) spdlog::info("rank {}: {}", comms.rank(), done);
        }
        return result;
    } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 1;
    }
}
