// hrr-gateway: the head node's daemon, world rank 0 of the display cluster's
// MPI job (CONFIG.md §1). It terminates the link to the remote renderer,
// plans view requests from the tracked head, and fans tiles out over MPI to
// the display nodes (ranks 1…N). See --help.
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>
#include <thread>

#include "common/cli/args.hpp"
#include "common/config/config_loader.hpp"
#include "gateway/gateway_core.hpp"
#include "gateway/status/status_json.hpp"
#include "gateway/status/status_server.hpp"
#ifdef HRR_HAVE_MPI
#include "common/mpi/cluster_comms.hpp"
#include "gateway/mpi_fanout.hpp"
#endif

namespace asio = boost::asio;
using namespace hrr;

namespace {

const char* usage_text =
    "usage: hrr-gateway --config FILE [--log-level LEVEL]     (as world rank 0 of the display cluster's mpirun)\n"
    "       hrr-gateway --check-config FILE                   (no MPI; exit 0 valid, 2 invalid, 1 unreadable)\n"
    "       hrr-gateway --print-default-config                (a complete, valid config with every default)\n"
    "  --config FILE           the cluster's JSON config (../shared/CONFIG.md); every rank reads the same file\n"
    "  --check-config FILE     print one line per error ('<JSON pointer>: <reason>') on stderr, or one\n"
    "                          summary line on stdout\n"
    "  --print-default-config  write the default config to stdout\n"
    "  --log-level LEVEL       trace, debug, info (default), warn, error\n"
    "  -h, --help              this text\n"
    "Started as: mpirun -n 1 hrr-gateway --config F : -n N hrr-displaynode --config F\n"
    "SIGTERM or SIGINT: BYE to the remote, stop to every node, every rank exits 0.\n"
    "SIGHUP: reload codecs, views, scene, display.eye_separation_m and gateway.tiles from FILE, link kept up\n"
    "        (an invalid file is refused with its error lines and the running settings stay).\n";

std::optional<config::ClusterConfig> load(const std::string& file, int& exit_code) { return config::load_or_report(file, "hrr-gateway", exit_code); }

// The tracking port (dtrack, json): datagrams to the core, on the io thread.
class TrackingReceiver {
public:
    TrackingReceiver(asio::io_context& io, const config::TrackingConfig& t, gateway::GatewayCore& core)
        : socket_(io, asio::ip::udp::endpoint(asio::ip::make_address(t.bind), std::uint16_t(t.port))), core_(core) {
        receive();
    }
    void close() {
        boost::system::error_code ignored;
        socket_.close(ignored);
    }

private:
    void receive() {
        socket_.async_receive_from(asio::buffer(buffer_), from_, [this](const boost::system::error_code& ec, std::size_t n) {
            if (ec == asio::error::operation_aborted) return;
            if (!ec) core_.on_tracking_datagram(std::string_view(buffer_.data(), n));
            receive();
        });
    }
    asio::ip::udp::socket socket_;
    asio::ip::udp::endpoint from_;
    std::array<char, 65536> buffer_{};
    gateway::GatewayCore& core_;
};

#ifdef HRR_HAVE_MPI
// SIGHUP: the file again, its run-time settings applied; an invalid file changes nothing.
class Reloader {
public:
    Reloader(asio::io_context& io, std::string file, gateway::GatewayCore& core) : signals_(io, SIGHUP), file_(std::move(file)), core_(core) {
        wait();
    }
    void stop() {
        boost::system::error_code ignored;
        signals_.cancel(ignored);
    }

private:
    void wait() {
        signals_.async_wait([this](const boost::system::error_code& ec, int) {
            if (ec) return;
            int code = 0;
            if (const auto reloaded = load(file_, code)) spdlog::info("SIGHUP: {} reloaded; changed: {}", file_, core_.apply_settings(*reloaded));
            else spdlog::error("SIGHUP: {} refused (see the lines above); the running settings stay", file_);
            wait();
        });
    }
    asio::signal_set signals_;
    std::string file_;
    gateway::GatewayCore& core_;
};

int run_daemon(const config::ClusterConfig& c, const std::string& file, int* argc, char*** argv) {
    mpi::MpiRuntime runtime(argc, argv);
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
    gateway::GatewayCore core(io, c, fanout);
    std::unique_ptr<TrackingReceiver> tracking;
    if (c.tracking.source == config::TrackingSource::dtrack || c.tracking.source == config::TrackingSource::json)
        tracking = std::make_unique<TrackingReceiver>(io, c.tracking, core);
    gateway::StatusServer status(io, c.status.listen, [&](const std::string& method, const std::string& target) {
        if (method != "GET") return gateway::HttpReply{405, "application/json", R"({"error": "only GET here"})"};
        if (target != "/status") return gateway::HttpReply{404, "application/json", R"({"error": "no such endpoint"})"};
        return gateway::HttpReply{200, "application/json", gateway::status_json(c, core.stats(), fanout.counters()).dump(1) + "\n"};
    });
    status.start();
    spdlog::info("status on http://{}:{}/status", c.status.listen.host, status.port());
    Reloader reloader(io, file, core);
    asio::signal_set signals(io, SIGINT, SIGTERM);
    asio::steady_timer bye_timer(io);
    signals.async_wait([&](const boost::system::error_code& ec, int signal) {
        if (ec) return;
        spdlog::info("signal {}: stopping", signal);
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
    std::thread io_thread([&] { io.run(); });
    spdlog::info("gateway up: {} ({})", config::summary(c), c.name);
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
    bool print_default = false;
    try {
        Args args(argc, argv);
        while (args.next()) {
            const std::string& a = args.flag();
            if (a == "--config") config_file = args.value();
            else if (a == "--check-config") check_file = args.value();
            else if (a == "--print-default-config") print_default = true;
            else if (a == "--log-level") spdlog::set_level(spdlog::level::from_str(args.value()));
            else if (a == "-h" || a == "--help") {
                std::fputs(usage_text, stdout);
                return 0;
            } else throw std::invalid_argument("unknown option '" + a + "'");
        }
        if (int(!config_file.empty()) + int(!check_file.empty()) + int(print_default) != 1)
            throw std::invalid_argument("give one of --config, --check-config and --print-default-config");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-gateway: %s\n%s", e.what(), usage_text);
        return 2;
    }
    if (print_default) {
        std::cout << config::default_config().dump(2) << "\n";
        return 0;
    }
    int exit_code = 0;
    if (!check_file.empty()) {
        const auto c = load(check_file, exit_code);
        if (c) std::printf("%s: %s\n", check_file.c_str(), config::summary(*c).c_str());
        return exit_code;
    }
    const auto c = load(config_file, exit_code);
    if (!c) return exit_code;
    try {
#ifdef HRR_HAVE_MPI
        return run_daemon(*c, config_file, &argc, &argv);
#else
        spdlog::error("this build has no MPI (apt-get install libopenmpi-dev, then rebuild): the gateway needs it to reach the nodes");
        return 1;
#endif
    } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 1;
    }
}
