// hrr-render-server: the reference HRR/1 render server. Ray-casts triangle
// meshes (OBJ/STL, optionally gzipped) with Embree and answers view requests
// with colour + depth tiles. See --help.
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

#include "common/cli/args.hpp"
#include "protocol/link_opener.hpp"
#include "protocol/tls.hpp"
#include "remote/server/render_server.hpp"
#include "remote/server/scene_renderer.hpp"
#ifdef HRR_HAVE_MPI
#include "remote/server/sort_last.hpp"
#endif

namespace asio = boost::asio;
using namespace hrr;

namespace {

#ifdef HRR_HAVE_MPI
// MPI for the lifetime of main: rank 0's render thread and the other ranks' main threads call it, one at a time.
struct MpiSession {
    int rank = 0, size = 1;
    MpiSession(int* argc, char*** argv) {
        int provided = 0;
        MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided);
        if (provided < MPI_THREAD_SERIALIZED) {
            MPI_Finalize();
            throw std::runtime_error("MPI does not offer MPI_THREAD_SERIALIZED");
        }
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
    }
    ~MpiSession() { MPI_Finalize(); }
};
#endif

struct CommandLine {
    std::optional<protocol::HostPort> listen, connect;
    std::vector<std::string> scenes;
    protocol::TlsFiles tls;
    unsigned threads = 0;
    bool mpi = false;
    remote::ServerOptions server;
};

const char* usage_text =
    "usage: hrr-render-server (--listen HOST:PORT | --connect HOST:PORT) [options]\n"
    "  --listen HOST:PORT      accept the display side's connection (port 0: any free port)\n"
    "  --connect HOST:PORT     connect to the display side, retrying until it is there (and again after it leaves)\n"
    "  --scene PATH            a mesh to serve: .obj or .stl, optionally .gz; repeatable; each OBJ group\n"
    "                          or STL solid is a variant. Default: the OpenFOAM motorbike when installed\n"
    "                          (openfoam-examples), else a built-in turbine\n"
    "  --threads N             threads for rendering and for encoding (default: all cores)\n"
    "  --zstd-level N          Zstandard level when a client asks for Zstd (default 1)\n"
    "  --lz4-acceleration N    LZ4 acceleration when a client asks for LZ4 (default 1)\n"
    "  --tls-cert FILE --tls-key FILE   present this certificate (PEM)\n"
    "  --tls-ca FILE           verify the peer against this CA bundle (PEM)\n"
    "  --max-request-pixels N  refuse (ERROR 6) a request whose views hold more than N pixels in all\n"
    "                          (default 67108864 = 8192 x 8192)\n"
    "  --handshake-timeout-ms N  a connection must finish TLS and say HELLO within N ms (default 10000)\n"
    "  --max-pending N         connections that may wait for their HELLO at once; more are refused (default 16)\n"
    "  --mpi                   sort-last over MPI ranks (start with mpirun): every rank renders a share of\n"
    "                          the parts, rank 0 composites by depth and serves the link\n"
    "  -h, --help              this text\n"
    "It logs one line when it is ready ('listening on …' or 'connecting to …') and serves one display\n"
    "system at a time; SIGINT or SIGTERM stop it.\n";

CommandLine parse(int argc, char** argv) {
    CommandLine c;
    Args args(argc, argv);
    while (args.next()) {
        const std::string& a = args.flag();
        if (a == "--listen") c.listen = protocol::parse_host_port(args.value());
        else if (a == "--connect") c.connect = protocol::parse_host_port(args.value());
        else if (a == "--scene") c.scenes.push_back(args.value());
        else if (a == "--threads") c.threads = unsigned(args.integer(1, 1024));
        else if (a == "--zstd-level") c.server.entropy_level.zstd_level = args.integer(-7, 22);
        else if (a == "--lz4-acceleration") c.server.entropy_level.lz4_acceleration = args.integer(1, 65537);
        else if (a == "--tls-cert") c.tls.certificate = args.value();
        else if (a == "--tls-key") c.tls.private_key = args.value();
        else if (a == "--tls-ca") c.tls.ca = args.value();
        else if (a == "--mpi") c.mpi = true;
        else if (a == "--max-request-pixels") c.server.max_request_pixels = std::uint64_t(args.integer64(1, 64ll * 16384 * 16384));
        else if (a == "--handshake-timeout-ms") c.server.handshake_timeout = std::chrono::milliseconds(args.integer(100, 600000));
        else if (a == "--max-pending") c.server.max_pending_connections = std::size_t(args.integer(1, 4096));
        else if (a == "-h" || a == "--help") {
            std::fputs(usage_text, stdout);
            std::exit(0);
        } else throw std::invalid_argument("unknown option '" + a + "'");
    }
    if (c.listen.has_value() == c.connect.has_value()) throw std::invalid_argument("give exactly one of --listen and --connect");
    if (c.tls.certificate.empty() != c.tls.private_key.empty()) throw std::invalid_argument("--tls-cert and --tls-key go together");
    c.server.threads = c.threads;
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("hrr-render-server"));
    spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");
    CommandLine c;
    try {
        c = parse(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-render-server: %s\n%s", e.what(), usage_text);
        return 2;
    }
    try {
        auto tls = c.tls.enabled() ? protocol::make_tls_context(c.tls) : nullptr;
        ThreadPool scene_pool(c.threads);
        remote::SceneSource source = remote::load_scene(c.scenes);
        std::string description = source.description;
#ifdef HRR_HAVE_MPI
        std::unique_ptr<MpiSession> mpi;  // declared before the renderer: it must outlive the sort-last ranks' goodbye
#endif
        std::unique_ptr<remote::Renderer> scene;
#ifdef HRR_HAVE_MPI
        if (c.mpi) {
            mpi = std::make_unique<MpiSession>(&argc, &argv);
            const auto owner = remote::assign_meshes(source.meshes, mpi->size);
            const remote::SceneInfo whole = remote::scene_info_of(source);
            auto local = remote::make_renderer(remote::share_of(source, owner, mpi->rank), scene_pool);
            if (mpi->rank != 0) {
                remote::run_sort_last_worker(MPI_COMM_WORLD, *local);
                return 0;
            }
            description += ", sort-last over " + std::to_string(mpi->size) + " MPI ranks";
            scene = std::make_unique<remote::SortLastRenderer>(MPI_COMM_WORLD, std::move(local), whole);
        }
#else
        if (c.mpi) throw std::runtime_error("--mpi: this build has no MPI (apt-get install libopenmpi-dev, then rebuild)");
#endif
        if (!scene) scene = remote::make_renderer(std::move(source), scene_pool);
        asio::io_context io;
        auto server_holder = std::make_unique<remote::RenderServer>(*scene, c.server);
        remote::RenderServer& server = *server_holder;
        std::unique_ptr<protocol::LinkOpener> opener;
        server.on_connection_closed([&](const protocol::CloseReason&) {
            if (opener) opener->reconnect();
        });
        opener = std::make_unique<protocol::LinkOpener>(io, c.listen, c.connect, [&](asio::ip::tcp::socket socket, bool accepted) {
            server.serve(std::move(socket), accepted, tls);
        });
        asio::signal_set signals(io, SIGINT, SIGTERM);
        asio::steady_timer give_up(io);
        signals.async_wait([&](const boost::system::error_code& ec, int signal) {
            if (ec) return;
            spdlog::info("signal {}: stopping", signal);
            opener->stop();
            // BYE goes out before the loop ends; a peer that never reads it is given 3 s.
            give_up.expires_after(std::chrono::seconds(3));
            give_up.async_wait([&](const boost::system::error_code& e) {
                if (!e) io.stop();
            });
            server.on_stopped([&] { asio::post(io, [&] { give_up.cancel(); io.stop(); }); });
            server.stop();
        });
        spdlog::info("{} ({}{})", opener->describe(), description, tls ? ", TLS" : "");
        io.run();
        const auto counters = server.counters();
        spdlog::info("served {} client(s), {} frame(s), {} dropped for want of link room, {} request(s) spoiled, {} over budget, "
                     "{} connection(s) refused",
                     counters.clients_served, counters.frames_sent, counters.frames_dropped, counters.requests_spoiled,
                     counters.requests_over_budget, counters.connections_refused);
        server_holder.reset();  // the render thread ends before the sort-last ranks are told to stop
        scene.reset();
        return 0;
    } catch (const std::exception& e) {
        spdlog::error("{}", e.what());
        return 1;
    }
}
