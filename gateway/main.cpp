// hrr-gateway: the head node's daemon, world rank 0 of the display cluster's
// MPI job (CONFIG.md §1). It terminates the link to the remote renderer,
// plans view requests from the tracked head, and fans tiles out over MPI to
// the display nodes (ranks 1…N). See --help.
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <thread>

#include "common/cli/args.hpp"
#include "common/cli/log_level.hpp"
#include "common/concurrency/callback_guard.hpp"
#include "common/config/config_loader.hpp"
#include "common/memory/huge_pages.hpp"
#include "gateway/gateway_core.hpp"
#include "gateway/service_notifier.hpp"
#include "gateway/settings_reloader.hpp"
#include "gateway/running_settings.hpp"
#include "gateway/settings_control.hpp"
#include "gateway/status/access_token.hpp"
#include "gateway/status/metrics_text.hpp"
#include "gateway/status/status_json.hpp"
#include "gateway/status/status_routes.hpp"
#include "gateway/status/status_server.hpp"
#include "gateway/tracking/tracking_port.hpp"
#ifdef HRR_HAVE_MPI
#include "common/mpi/cluster_comms.hpp"
#include "gateway/mpi_fanout.hpp"
#endif

namespace asio = boost::asio;
using namespace hrr;

namespace {

const std::string usage_text = std::string() +
    "usage: hrr-gateway --config FILE [--log-level LEVEL]     (as world rank 0 of the display cluster's mpirun)\n"
    "       hrr-gateway --check-config FILE [--skip-files]    (no MPI; exit 0 valid, 2 invalid, 1 unreadable)\n"
    "       hrr-gateway --print-default-config                (a complete, valid config with every default)\n"
    "  --config FILE           the cluster's JSON config (every key: docs/configuration.md, installed in\n"
    "                          share/doc/hrr_gateway/); every rank reads the same file\n"
    "  --check-config FILE     print one line per error ('<JSON pointer>: <reason>') on stderr, or one\n"
    "                          summary line on stdout\n"
    "  --skip-files            with --check-config: check everything but the existence and modes of the files\n"
    "                          the config names (a config prepared for another machine, a shipped example)\n"
    "  --print-default-config  write the default config to stdout\n"
    "                          A config that opens the cluster beyond loopback without a status token or a\n"
    "                          listening link without mutual TLS is invalid unless marked insecure\n"
    "                          (docs/operations.md, \"Securing the link and the endpoint\")\n"
    "  --log-level LEVEL       trace, debug, info (default), warn, error\n"
    "  -h, --help              this text\n"
    "Started as: mpirun -n 1 hrr-gateway --config F : -n N hrr-displaynode --config F\n"
    "SIGTERM or SIGINT: BYE to the remote, stop to every node, every rank exits 0.\n"
    "SIGHUP: reload the run-time settings (" + gateway::run_time_setting_names() + ") from FILE, link kept up\n"
    "        (an invalid file is refused with its error lines and the running settings stay).\n";

std::optional<config::ClusterConfig> load(const std::string& file, int& exit_code) { return config::load_or_report(file, "hrr-gateway", exit_code); }

// Open MPI's single copy to a node of this host (CMA) pins every page of each tile sent, and the tiles are
// fresh memory each frame: on 4 KiB pages the fan-out ran a fifth to a third slower (bench/RESULTS.md).
// Said once at the start, so an operator sees why; what the kernel then grants is its own affair.
void log_tile_memory_pages() {
    const auto pages = memory::malloc_huge_pages();
    switch (pages) {
        case memory::HugePages::always:
        case memory::HugePages::for_malloc:
            spdlog::info("tile memory: malloc gets transparent huge pages where the kernel has them ({})", memory::to_string(pages));
            return;
        case memory::HugePages::reserved:
            spdlog::info("tile memory: malloc maps the reserved HugeTLB pool (glibc.malloc.hugetlb ≥ 2), 4 KiB pages where it is empty");
            return;
        case memory::HugePages::none:
        case memory::HugePages::unknown:
            break;
    }
    spdlog::warn("tile memory on 4 KiB pages (transparent huge pages: {}): MPI's single copy to display nodes on this host pins "
                 "each page of every tile, which slows the fan-out; run the ranks with GLIBC_TUNABLES=glibc.malloc.hugetlb=1 "
                 "(hrr-launch does) or set /sys/kernel/mm/transparent_hugepage/enabled to always",
                 memory::to_string(pages));
}

#ifdef HRR_HAVE_MPI
std::vector<std::string> screen_names(const config::ClusterConfig& c) {
    std::vector<std::string> names;
    for (const auto& s : c.screens) names.push_back(s.name);
    return names;
}

// The signals that stop or reload the job: blocked from before MPI starts its own threads (which then
// never take them) until their handlers are in place, and ignored again once the handlers are gone,
// so that an early SIGHUP or a second SIGTERM (systemd signals the group) never kills rank 0.
sigset_t job_signals() {
    sigset_t set;
    sigemptyset(&set);
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
    return set;
}

int serve(const config::ClusterConfig& c, const std::string& file, std::optional<gateway::AccessToken> token);

int run_daemon(const config::ClusterConfig& c, const std::string& file, std::optional<gateway::AccessToken> token, int* argc, char*** argv) {
    const sigset_t signals = job_signals();
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    mpi::MpiRuntime runtime(argc, argv);
    int code = 0;
    try {
        code = serve(c, file, std::move(token));
    } catch (const std::exception& e) {
        // After MPI_Init a rank that returns leaves the others waiting: the whole job ends, with the reason.
        spdlog::error("{}", e.what());
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &ignore, nullptr);
    pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);
    return code;
}

int serve(const config::ClusterConfig& c, const std::string& file, std::optional<gateway::AccessToken> token) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    if (comms.rank() != mpi::gateway_rank) throw std::runtime_error("hrr-gateway must be world rank 0 (CONFIG.md §1)");
    if (comms.size() - 1 != int(c.nodes.size())) {
        spdlog::error("the config lists {} display nodes, the MPI job has {}: start it as 'mpirun -n 1 hrr-gateway : -n {} hrr-displaynode'",
                      c.nodes.size(), comms.size() - 1, c.nodes.size());
        MPI_Abort(MPI_COMM_WORLD, 2);
    }
    gateway::MpiFanout fanout(comms, std::size_t(c.gateway.node_queue_frames));
    asio::io_context io;
    auto work = asio::make_work_guard(io);
    gateway::GatewayCore core(io, c, fanout, protocol::TimerService::steady(), &fanout.motion_to_photon());
    std::unique_ptr<gateway::tracking::TrackingPort> tracking;
    if (c.tracking.source == config::TrackingSource::dtrack || c.tracking.source == config::TrackingSource::json)
        tracking = std::make_unique<gateway::tracking::TrackingPort>(io, c.tracking, [&core](std::string_view d, std::string_view from) { core.on_tracking_datagram(d, from); });
    gateway::SettingsControl settings(
        c, file, [&](const gateway::RunningSettings& next) { return core.apply_settings(next); },
        [&](const gateway::RunningSettings& next) { return core.settings_problems(next); });
    // The menu's layout and variants go where a POST's go: the running settings have one keeper.
    core.post_settings_with([&](const nlohmann::json& patch) { return settings.post(patch).errors; });
    const gateway::StatusRoutes routes(
        {[&] { return gateway::status_json(c, core.stats(), fanout.counters()); },
         [&] { return gateway::metrics_text(core.stats(), fanout.counters()); },
         screen_names(c),
         [&](const std::string& screen) { return fanout.screen_image(screen); },
         [&] { return settings.effective(); },
         [&](std::string_view body) {
             auto outcome = settings.post(body);
             if (outcome.applied) spdlog::info("POST /settings: changed: {}", outcome.changed);
             else spdlog::warn("POST /settings refused: {}", outcome.errors.empty() ? "" : outcome.errors.front());
             return outcome;
         },
         [&](std::string_view action) {
             std::string refused = core.act(action);
             if (refused.empty()) spdlog::info("POST /actions: {}", action);
             return refused;
         }},
        gateway::StatusAccess{std::move(token), c.status.allowed_hosts});
    gateway::StatusServer status(io, c.status.listen, [&](const gateway::HttpRequest& request) { return routes(request); });
    status.start();
    spdlog::info("status page on http://{}:{}/{}", c.status.listen.host, status.port(), c.status.token_file.empty() ? "" : "?token=…");
    gateway::SettingsReloader reloader(io, settings);
    gateway::ServiceNotifier service(
        io, [&] { return c.remote.role == config::LinkRole::listen || core.stats().link.state == gateway::LinkState::up; },
        [&] {
            const auto s = core.stats();
            return fmt::format("link {}, {} link(s), {:.1f} remote frames/s, {} complete", gateway::to_string(s.link.state), s.link.connects,
                               s.frames_per_s, s.frames.complete);
        });
    asio::signal_set signals(io, SIGINT, SIGTERM);
    asio::steady_timer bye_timer(io);
    signals.async_wait([&](const boost::system::error_code& ec, int signal) {
        if (ec) return;
        spdlog::info("signal {}: stopping", signal);
        service.stopping();
        core.stop();  // BYE to the remote
        status.stop();
        reloader.stop();
        if (tracking) tracking->close();
        // A moment for BYE to leave, then every node is told.
        bye_timer.expires_after(std::chrono::milliseconds(200));
        bye_timer.async_wait([&](const boost::system::error_code&) { fanout.stop(); });
        signals.async_wait([](const boost::system::error_code&, int) {});  // a second signal (systemd signals the group) is harmless
    });
    core.start();
    service.start();
    const sigset_t stop_and_reload = job_signals();
    pthread_sigmask(SIG_UNBLOCK, &stop_and_reload, nullptr);  // the handlers are in place; the io thread inherits this
    std::thread io_thread([&] { io.run(); });
    spdlog::info("gateway up: {} ({})", config::summary(c), c.name);
    log_tile_memory_pages();
    fanout.run();  // this thread is the process's one MPI thread, until every node was told to stop
    work.reset();
    io.stop();
    io_thread.join();
    const auto s = core.stats();
    spdlog::info("stopped: {} link(s), {} frame(s) complete, {} cut off, {} request(s)", s.link.connects, s.frames.complete, s.frames.cut_off,
                 s.requested);
    return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("hrr-gateway"));
    // Under journald the journal stamps each line itself.
    spdlog::set_pattern(std::getenv("JOURNAL_STREAM") ? "[%l] %v" : "[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
    std::string config_file, check_file;
    bool print_default = false, skip_files = false;
    try {
        Args args(argc, argv);
        while (args.next()) {
            const std::string& a = args.flag();
            if (a == "--config") config_file = args.value();
            else if (a == "--check-config") check_file = args.value();
            else if (a == "--print-default-config") print_default = true;
            else if (a == "--skip-files") skip_files = true;
            else if (a == "--log-level") spdlog::set_level(log_level(args.value()));
            else if (a == "-h" || a == "--help") {
                std::fputs(usage_text.c_str(), stdout);
                return 0;
            } else throw std::invalid_argument("unknown option '" + a + "'");
        }
        if (int(!config_file.empty()) + int(!check_file.empty()) + int(print_default) != 1)
            throw std::invalid_argument("give one of --config, --check-config and --print-default-config");
        if (skip_files && check_file.empty()) throw std::invalid_argument("--skip-files goes with --check-config");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-gateway: %s\n%s", e.what(), usage_text.c_str());
        return 2;
    }
    if (print_default) {
        std::cout << config::default_config().dump(2) << "\n";
        return 0;
    }
    int exit_code = 0;
    if (!check_file.empty()) {
        const auto c = config::load_or_report(check_file, "hrr-gateway", exit_code,
                                              skip_files ? config::NamedFiles::skipped : config::NamedFiles::checked);
        if (c) std::printf("%s: %s\n", check_file.c_str(), config::summary(*c).c_str());
        return exit_code;
    }
    const auto c = load(config_file, exit_code);
    if (!c) return exit_code;
    for (const std::string& exposure : config::insecure_exposures(*c)) spdlog::warn("{}", exposure);
    try {
#ifdef HRR_HAVE_MPI
        // The token before MPI: a file that cannot serve one stops rank 0 before the job exists.
        std::optional<gateway::AccessToken> token;
        if (!c->status.token_file.empty()) token = gateway::AccessToken::from_file(c->status.token_file);
        return run_daemon(*c, config_file, std::move(token), &argc, &argv);
#else
        spdlog::error("this build has no MPI (apt-get install libopenmpi-dev, then rebuild): the gateway needs it to reach the nodes");
        return 1;
#endif
    } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 1;
    }
}
