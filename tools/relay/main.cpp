// hrr-link-relay: a link between two sites, on one machine (bench/e2e, fault tests): connections to
// --listen are carried to --connect with a one-way delay and a byte rate in each direction and a
// bounded buffer. SIGUSR1 cuts the link for --cut-ms, every connection closed; SIGUSR2 silences it
// for --cut-ms, connections held open and carrying nothing (only timeouts notice); new connections are
// closed as they come either way. SIGTERM or SIGINT stop it. It logs one line when it is ready: "relay listening on …".
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>

#include "common/cli/args.hpp"
#include "tools/relay/link_relay.hpp"

using namespace hrr;

namespace {
const char* usage_text =
    "usage: hrr-link-relay --listen HOST:PORT --connect HOST:PORT [--delay-ms N] [--rate-mbit R] [--buffer-kib K] [--cut-ms N]\n"
    "  --listen HOST:PORT   where the relay accepts (port 0: any free port, logged)\n"
    "  --connect HOST:PORT  where each connection is carried to\n"
    "  --delay-ms N         one-way delay in each direction (default 0): the round trip gains 2 N\n"
    "  --rate-mbit R        each direction's rate in Mbit/s (default: unlimited)\n"
    "  --buffer-kib K       bytes held per direction before the relay stops reading (default 4096)\n"
    "  --cut-ms N           how long SIGUSR1 (connections closed) or SIGUSR2 (silence) cuts the link (default 3000)\n"
    "  -h, --help           this text\n";
}

int main(int argc, char** argv) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("hrr-link-relay"));
    spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
    std::optional<HostPort> listen, target;
    relay::Shaping shaping;
    int cut_ms = 3000;
    try {
        Args args(argc, argv);
        while (args.next()) {
            const std::string& a = args.flag();
            if (a == "--listen") listen = parse_host_port(args.value());
            else if (a == "--connect") target = parse_host_port(args.value());
            else if (a == "--delay-ms") shaping.delay = std::chrono::milliseconds(args.integer(0, 60000));
            else if (a == "--rate-mbit") shaping.bytes_per_second = args.real() * 1e6 / 8;
            else if (a == "--buffer-kib") shaping.buffer_bytes = std::size_t(args.integer(1, 1 << 20)) * 1024;
            else if (a == "--cut-ms") cut_ms = args.integer(1, 3600000);
            else if (a == "-h" || a == "--help") {
                std::fputs(usage_text, stdout);
                return 0;
            } else throw std::invalid_argument("unknown option '" + a + "'");
        }
        if (!listen || !target) throw std::invalid_argument("--listen and --connect are both needed");
        if (shaping.bytes_per_second < 0) throw std::invalid_argument("--rate-mbit must not be negative");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-link-relay: %s\n%s", e.what(), usage_text);
        return 2;
    }
    try {
        boost::asio::io_context io;
        relay::LinkRelay relay(io, *listen, *target, shaping, shaping);
        relay.start();
        spdlog::info("relay listening on {}:{} → {}:{} (delay {} ms each way, {} Mbit/s, buffer {} KiB)", listen->host, relay.port(),
                     target->host, target->port, shaping.delay.count() / 1000,
                     shaping.bytes_per_second > 0 ? std::to_string(shaping.bytes_per_second * 8 / 1e6) : std::string("unlimited"),
                     shaping.buffer_bytes / 1024);
        boost::asio::signal_set cuts(io, SIGUSR1, SIGUSR2);
        std::function<void()> wait_cut = [&] {
            cuts.async_wait([&](const boost::system::error_code& ec, int signal) {
                if (ec) return;
                relay.cut(std::chrono::milliseconds(cut_ms), signal == SIGUSR2 ? relay::CutKind::silent : relay::CutKind::close);
                wait_cut();
            });
        };
        wait_cut();
        boost::asio::signal_set stops(io, SIGINT, SIGTERM);
        stops.async_wait([&](const boost::system::error_code&, int) {
            relay.stop();
            cuts.cancel();
        });
        io.run();
        const auto& c = relay.counters();
        spdlog::info("relay stopped: {} connection(s), {} refused while cut, {} bytes forward, {} back", c.connections, c.refused_while_cut,
                     c.bytes_forward, c.bytes_back);
        return 0;
    } catch (const std::exception& e) {
        spdlog::error("hrr-link-relay: {}", e.what());
        return 1;
    }
}
