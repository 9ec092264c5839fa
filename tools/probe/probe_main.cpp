// hrr-probe: checks an HRR/1 link from either end.
//   hrr-probe serve   — a test-pattern server (answers views with raw tiles)
//   hrr-probe request — a client that asks for a short orbit and reports per frame
// Either may listen or connect (--listen / --connect), with optional TLS.
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <string>

#include "common/cli/args.hpp"
#include "protocol/link_opener.hpp"
#include "protocol/session.hpp"
#include "protocol/tls.hpp"
#include "tools/probe/probe_client.hpp"
#include "tools/probe/test_pattern.hpp"
#include <algorithm>
#include <filesystem>

namespace asio = boost::asio;
using namespace hrr::protocol;

namespace {

struct CommandLine {
    std::string mode;
    std::optional<HostPort> listen;
    std::optional<HostPort> connect;
    TlsFiles tls;
    hrr::probe::ClientOptions client;
    bool exit_after_client = false;
};

void usage(std::FILE* out) {
    std::fputs(
        "usage: hrr-probe serve   (--listen HOST:PORT | --connect HOST:PORT) [--exit-after-client] [TLS]\n"
        "       hrr-probe request (--connect HOST:PORT | --listen HOST:PORT) [--frames N] [--views N] [--size WxH]\n"
        "                         [--png DIR] [--color rgba8|jpeg] [--quality 1..100] [--subsampling 444|422|420]\n"
        "                         [--depth f32|u24|quant24|quant16|zfp] [--zfp P] [--entropy none|lz4|zstd]\n"
        "                         [--tile N] [--no-flags] [TLS]\n"
        "TLS:   --tls-cert FILE --tls-key FILE (present a certificate)  --tls-ca FILE (verify the peer)\n"
        "serve answers every VIEW_REQUEST with a test pattern in raw RGBA8 + F32 tiles. request asks any HRR/1\n"
        "server for an orbit of views around its bounds, decodes every frame, and prints per frame its tiles,\n"
        "bytes and request-to-frame latency; --png writes each view's colour and depth as PNG.\n"
        "With --listen, the line 'listening on HOST:PORT' tells the port (useful with port 0).\n",
        out);
}

Codec codec_named(const std::string& name, Layer layer) {
    for (std::uint8_t i = 0; i < codec_count; ++i) {
        std::string known = to_string(static_cast<Codec>(i));
        std::transform(known.begin(), known.end(), known.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
        if (known == name && codec_fits_layer(static_cast<Codec>(i), layer)) return static_cast<Codec>(i);
    }
    throw std::invalid_argument("'" + name + "' is not a " + (layer == Layer::color ? "colour codec (rgba8, jpeg)" : "depth codec (f32, u24, quant24, quant16, zfp)"));
}
Entropy entropy_named(const std::string& name) {
    if (name == "none") return Entropy::none;
    if (name == "lz4") return Entropy::lz4;
    if (name == "zstd") return Entropy::zstd;
    throw std::invalid_argument("'" + name + "' is not an entropy stage (none, lz4, zstd)");
}
JpegSubsampling subsampling_named(const std::string& name) {
    if (name == "444") return JpegSubsampling::s444;
    if (name == "422") return JpegSubsampling::s422;
    if (name == "420") return JpegSubsampling::s420;
    throw std::invalid_argument("'" + name + "' is not a subsampling (444, 422, 420)");
}

CommandLine parse(int argc, char** argv) {
    if (argc < 2) throw std::invalid_argument("no mode given");
    CommandLine c;
    c.mode = argv[1];
    if (c.mode == "-h" || c.mode == "--help") {
        usage(stdout);
        std::exit(0);
    }
    if (c.mode != "serve" && c.mode != "request") throw std::invalid_argument("unknown mode '" + c.mode + "'");
    hrr::Args args(argc, argv, 2);
    while (args.next()) {
        const std::string& a = args.flag();
        auto value = [&] { return args.value(); };
        auto number = [&](int low, int high) { return args.integer(low, high); };
        if (a == "--listen") c.listen = parse_host_port(value());
        else if (a == "--connect") c.connect = parse_host_port(value());
        else if (a == "--tls-cert") c.tls.certificate = value();
        else if (a == "--tls-key") c.tls.private_key = value();
        else if (a == "--tls-ca") c.tls.ca = value();
        else if (a == "--frames") c.client.frames = number(1, 1000000);
        else if (a == "--views") c.client.views = number(1, max_views);
        else if (a == "--png") c.client.png_dir = value();
        else if (a == "--color") c.client.settings.color_codec = codec_named(value(), Layer::color);
        else if (a == "--depth") c.client.settings.depth_codec = codec_named(value(), Layer::depth);
        else if (a == "--entropy") c.client.settings.color_entropy = c.client.settings.depth_entropy = entropy_named(value());
        else if (a == "--quality") c.client.settings.jpeg_quality = static_cast<std::uint8_t>(number(1, 100));
        else if (a == "--subsampling") c.client.settings.jpeg_subsampling = subsampling_named(value());
        else if (a == "--zfp") c.client.settings.zfp_parameter = args.real();
        else if (a == "--tile") c.client.settings.tile_size = static_cast<std::uint16_t>(number(64, 1024));
        else if (a == "--no-flags") c.client.settings.tile_flags_allowed = 0;
        else if (a == "--exit-after-client") c.exit_after_client = true;
        else if (a == "--size") {
            const std::string v = value();
            const auto x = v.find('x');
            if (x == std::string::npos) throw std::invalid_argument("--size wants WxH, got " + v);
            const int w = std::atoi(v.substr(0, x).c_str()), h = std::atoi(v.substr(x + 1).c_str());
            if (w < 1 || h < 1 || w > max_view_extent || h > max_view_extent)
                throw std::invalid_argument("--size " + v + " is outside 1..16384");
            c.client.width = static_cast<std::uint16_t>(w);
            c.client.height = static_cast<std::uint16_t>(h);
        } else if (a == "-h" || a == "--help") {
            usage(stdout);
            std::exit(0);
        } else throw std::invalid_argument("unknown option '" + a + "'");
    }
    if (c.listen.has_value() == c.connect.has_value()) throw std::invalid_argument("give exactly one of --listen and --connect");
    if (c.tls.certificate.empty() != c.tls.private_key.empty()) throw std::invalid_argument("--tls-cert and --tls-key go together");
    if (c.client.settings.tile_size % 16 != 0) throw std::invalid_argument("--tile must be a multiple of 16");
    if (c.client.png_dir) std::filesystem::create_directories(*c.client.png_dir);
    return c;
}


std::unique_ptr<LinkOpener> open_link(asio::io_context& io, const CommandLine& c, LinkOpener::OnSocket on_socket) {
    auto opener = std::make_unique<LinkOpener>(io, c.listen, c.connect, std::move(on_socket));
    std::printf("%s\n", opener->describe().c_str());
    std::fflush(stdout);
    return opener;
}

int serve(const CommandLine& c, std::shared_ptr<asio::ssl::context> tls) {
    asio::io_context io;
    int exit_code = 0;
    std::unique_ptr<LinkOpener> opener;
    opener = open_link(io, c, [&](asio::ip::tcp::socket socket, bool accepted) {
        SessionOptions o;
        o.hello = Hello{Role::server, 1, 1, (1u << unsigned(Codec::rgba8)) | (1u << unsigned(Codec::f32)), default_max_payload,
                        "hrr-probe/0.1 test pattern"};
        auto session = Session::create(std::move(socket), tls, accepted, o);
        auto settings = std::make_shared<CodecSettings>();
        auto frame_id = std::make_shared<std::uint64_t>(0);
        session->on_message([settings, frame_id](Session& s, Message&& m) {
            if (auto* r = std::get_if<ViewRequest>(&m)) {
                for (auto& part : hrr::probe::test_pattern_frame(++*frame_id, *r, *settings)) s.send(std::move(part));
            } else if (auto* cs = std::get_if<CodecSettings>(&m)) {
                *settings = *cs;
                settings->color_codec = Codec::rgba8;  // what the test pattern can encode, whatever was asked
                settings->depth_codec = Codec::f32;
            } else if (std::holds_alternative<BoundsRequest>(m)) {
                s.send(Bounds{{0, 0, 0}, 1.0, 0});
            } else if (auto* a = std::get_if<Animation>(&m)) {
                s.send(AnimationInfo{1, a->timestep >= 0 ? 0 : -1});
            } else if (auto* v = std::get_if<Variant>(&m)) {
                s.send(VariantInfo{v->name, v->visible});
            }
        });
        session->on_closed([&](Session& s, const CloseReason& why) {
            std::printf("client %s left%s%s\n", s.peer_address().c_str(), why.error ? ": " : "",
                        why.error ? why.error->text.c_str() : "");
            std::fflush(stdout);
            if (c.exit_after_client) {
                exit_code = why.error && !why.sent_by_peer ? 1 : 0;
                opener->stop();
                io.stop();
            }
        });
        session->start();
    });
    asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
    io.run();
    return exit_code;
}

int request(const CommandLine& c, std::shared_ptr<asio::ssl::context> tls) {
    asio::io_context io;
    hrr::ThreadPool pool(0);
    hrr::probe::ProbeClient client(c.client, pool);
    std::optional<CloseReason> ended;
    std::optional<SessionCounters> counters;
    std::unique_ptr<LinkOpener> opener;
    opener = open_link(io, c, [&](asio::ip::tcp::socket socket, bool accepted) {
        opener->stop();  // one link is all a client needs
        SessionOptions o;
        o.hello = Hello{Role::client, 1, 1, all_codecs_mask, default_max_payload, "hrr-probe/0.1"};
        o.ping_interval = std::chrono::milliseconds(200);
        auto session = Session::create(std::move(socket), tls, accepted, o);
        session->on_message([&](Session& s, Message&& m) { client.on_message(s, std::move(m)); });
        session->on_closed([&](Session& s, const CloseReason& why) {
            ended = why;
            counters = s.counters();
            io.stop();
        });
        session->start();
    });
    asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) { io.stop(); });
    io.run();
    const auto& r = client.report();
    if (counters) {
        std::printf("%d frame(s), mean latency %.2f ms, %.2f MB of tiles, %.2f MB in, %.2f kB out, round trip %s\n", r.frames,
                    r.frames ? r.latency_sum_ms / r.frames : 0.0, double(r.tile_bytes) / 1e6, double(counters->bytes_in) / 1e6,
                    double(counters->bytes_out) / 1e3,
                    counters->last_rtt ? (std::to_string(double(counters->last_rtt->count()) / 1e6) + " ms").c_str() : "not measured");
    }
    if (ended && ended->error && !r.decode_error) {
        std::fprintf(stderr, "link ended with error: %s\n", ended->error->text.c_str());
        return 1;
    }
    return r.frames == c.client.frames && !r.decode_error ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    CommandLine c;
    try {
        c = parse(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-probe: %s\n", e.what());
        usage(stderr);
        return 2;
    }
    spdlog::set_default_logger(spdlog::stderr_color_mt("hrr-probe"));
    spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    try {
        auto tls = c.tls.enabled() ? make_tls_context(c.tls) : nullptr;
        return c.mode == "serve" ? serve(c, tls) : request(c, tls);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-probe: %s\n", e.what());
        return 1;
    }
}
