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

#include "protocol/endpoint.hpp"
#include "protocol/session.hpp"
#include "protocol/tls.hpp"
#include "tools/probe/test_pattern.hpp"

namespace asio = boost::asio;
using namespace hrr::protocol;

namespace {

struct CommandLine {
    std::string mode;
    std::optional<HostPort> listen;
    std::optional<HostPort> connect;
    TlsFiles tls;
    int frames = 5;
    int views = 1;
    std::uint16_t width = 640;
    std::uint16_t height = 480;
    bool exit_after_client = false;
};

void usage(std::FILE* out) {
    std::fputs(
        "usage: hrr-probe serve   (--listen HOST:PORT | --connect HOST:PORT) [--exit-after-client] [TLS]\n"
        "       hrr-probe request (--connect HOST:PORT | --listen HOST:PORT) [--frames N] [--views N] [--size WxH] [TLS]\n"
        "TLS:   --tls-cert FILE --tls-key FILE (present a certificate)  --tls-ca FILE (verify the peer)\n"
        "serve answers every VIEW_REQUEST with a test pattern in raw RGBA8 + F32 tiles; request asks for an\n"
        "orbit of views and prints, per frame, its tiles, bytes and request-to-frame latency.\n"
        "With --listen, the line 'listening on HOST:PORT' tells the port (useful with port 0).\n",
        out);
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
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        auto number = [&](int low, int high) {
            const std::string v = value();
            std::size_t used = 0;
            const int n = std::stoi(v, &used);
            if (used != v.size() || n < low || n > high)
                throw std::invalid_argument(a + " " + v + " is not a number in " + std::to_string(low) + ".." + std::to_string(high));
            return n;
        };
        if (a == "--listen") c.listen = parse_host_port(value());
        else if (a == "--connect") c.connect = parse_host_port(value());
        else if (a == "--tls-cert") c.tls.certificate = value();
        else if (a == "--tls-key") c.tls.private_key = value();
        else if (a == "--tls-ca") c.tls.ca = value();
        else if (a == "--frames") c.frames = number(1, 1000000);
        else if (a == "--views") c.views = number(1, max_views);
        else if (a == "--exit-after-client") c.exit_after_client = true;
        else if (a == "--size") {
            const std::string v = value();
            const auto x = v.find('x');
            if (x == std::string::npos) throw std::invalid_argument("--size wants WxH, got " + v);
            const int w = std::stoi(v.substr(0, x)), h = std::stoi(v.substr(x + 1));
            if (w < 1 || h < 1 || w > max_view_extent || h > max_view_extent)
                throw std::invalid_argument("--size " + v + " is outside 1..16384");
            c.width = static_cast<std::uint16_t>(w);
            c.height = static_cast<std::uint16_t>(h);
        } else if (a == "-h" || a == "--help") {
            usage(stdout);
            std::exit(0);
        } else throw std::invalid_argument("unknown option '" + a + "'");
    }
    if (c.listen.has_value() == c.connect.has_value()) throw std::invalid_argument("give exactly one of --listen and --connect");
    if (c.tls.certificate.empty() != c.tls.private_key.empty()) throw std::invalid_argument("--tls-cert and --tls-key go together");
    return c;
}

std::uint64_t now_ns() {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

// Hands over a connected socket, whichever side opened the TCP connection.
class LinkOpener {
public:
    using OnSocket = std::function<void(asio::ip::tcp::socket, bool accepted)>;
    LinkOpener(asio::io_context& io, const CommandLine& c, OnSocket on_socket) {
        if (c.listen) {
            listener_ = std::make_shared<Listener>(io, *c.listen, [on_socket](asio::ip::tcp::socket s) { on_socket(std::move(s), true); });
            std::printf("listening on %s:%u\n", c.listen->host.c_str(), listener_->port());
            std::fflush(stdout);
            listener_->start();
        } else {
            connector_ = std::make_shared<Connector>(
                io, *c.connect, std::chrono::milliseconds(500), std::chrono::milliseconds(0),
                [on_socket](asio::ip::tcp::socket s) { on_socket(std::move(s), false); }, nullptr);
            connector_->start();
        }
    }
    void stop() {
        if (listener_) listener_->stop();
        if (connector_) connector_->stop();
    }

private:
    std::shared_ptr<Listener> listener_;
    std::shared_ptr<Connector> connector_;
};

int serve(const CommandLine& c, std::shared_ptr<asio::ssl::context> tls) {
    asio::io_context io;
    int exit_code = 0;
    std::unique_ptr<LinkOpener> opener;
    opener = std::make_unique<LinkOpener>(io, c, [&](asio::ip::tcp::socket socket, bool accepted) {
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

hrr::math::Mat4 orbit_view(double degrees) {
    const double a = degrees * M_PI / 180.0;
    hrr::math::Mat4 m = hrr::math::identity();
    m[0] = std::cos(a);
    m[2] = -std::sin(a);
    m[8] = std::sin(a);
    m[10] = std::cos(a);
    m[14] = -3.0;
    return m;
}

hrr::math::Mat4 perspective(double fovy_degrees, double aspect, double near, double far) {
    const double f = 1.0 / std::tan(fovy_degrees * M_PI / 360.0);
    hrr::math::Mat4 p{};
    p[0] = f / aspect;
    p[5] = f;
    p[10] = (far + near) / (near - far);
    p[11] = -1.0;
    p[14] = 2.0 * far * near / (near - far);
    return p;
}

int request(const CommandLine& c, std::shared_ptr<asio::ssl::context> tls) {
    asio::io_context io;
    int received = 0;
    double latency_sum_ms = 0;
    std::optional<CloseReason> ended;
    std::optional<SessionCounters> counters;
    std::uint64_t next_request = 0;
    std::unique_ptr<LinkOpener> opener;
    struct FrameTally {
        std::uint64_t begin_client_time = 0;
        std::size_t tiles = 0, flagged = 0, bytes = 0, views = 0;
    } tally;
    auto send_request = [&](Session& s) {
        ViewRequest r;
        r.request_id = ++next_request;
        r.client_time_ns = now_ns();
        for (int v = 0; v < c.views; ++v) {
            ViewSpec spec;
            spec.view_id = static_cast<std::uint16_t>(v);
            spec.width = c.width;
            spec.height = c.height;
            spec.depth_convention = v % 2 ? DepthConvention::reversed : DepthConvention::standard;
            spec.view = orbit_view(10.0 * double(next_request) + 90.0 * v);
            spec.projection = perspective(60.0, double(c.width) / c.height, 0.1, 100.0);
            r.views.push_back(spec);
        }
        s.send(std::move(r));
    };
    opener = std::make_unique<LinkOpener>(io, c, [&](asio::ip::tcp::socket socket, bool accepted) {
        opener->stop();  // one link is all a client needs
        SessionOptions o;
        o.hello = Hello{Role::client, 1, 1, all_codecs_mask, default_max_payload, "hrr-probe/0.1"};
        o.ping_interval = std::chrono::milliseconds(200);
        auto session = Session::create(std::move(socket), tls, accepted, o);
        session->on_message([&](Session& s, Message&& m) {
            if (auto* h = std::get_if<Hello>(&m)) {
                std::printf("connected to %s (%s), codecs 0x%02x\n", s.peer_address().c_str(), h->software.c_str(), h->codec_caps);
                CodecSettings settings;
                settings.tile_flags_allowed = tile_flag::background;
                settings.tile_size = 128;
                s.send(settings);
                Light headlight;
                headlight.enabled = true;
                headlight.position = {0, 0, 1, 0};
                headlight.diffuse = {1, 1, 1, 1};
                s.send(Lights{{headlight}});
                s.send(Animation{0});
                s.send(Variant{"pattern", true});
                s.send(BoundsRequest{});
                send_request(s);
            } else if (auto* b = std::get_if<Bounds>(&m)) {
                std::printf("bounds: centre (%g, %g, %g), radius %g\n", b->center[0], b->center[1], b->center[2], b->radius);
            } else if (auto* a = std::get_if<AnimationInfo>(&m)) {
                std::printf("animation: %u timesteps, current %d\n", a->timestep_count, a->current);
            } else if (auto* v = std::get_if<VariantInfo>(&m)) {
                std::printf("variant '%s' %s\n", v->name.c_str(), v->visible ? "visible" : "hidden");
            } else if (auto* fb = std::get_if<FrameBegin>(&m)) {
                tally = FrameTally{fb->client_time_ns, 0, 0, 0, fb->views.size()};
            } else if (auto* t = std::get_if<Tile>(&m)) {
                ++tally.tiles;
                tally.flagged += t->tile_flags != 0;
                tally.bytes += t->data.size();
            } else if (auto* fe = std::get_if<FrameEnd>(&m)) {
                const double latency = double(now_ns() - tally.begin_client_time) / 1e6;
                latency_sum_ms += latency;
                ++received;
                std::printf("frame %3llu: %zu view(s), %4zu tiles (%zu background), %8.2f kB, latency %7.2f ms\n",
                            static_cast<unsigned long long>(fe->frame_id), tally.views, tally.tiles, tally.flagged,
                            double(tally.bytes) / 1e3, latency);
                std::fflush(stdout);
                if (received < c.frames) send_request(s);
                else s.close();
            }
        });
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
    if (counters) {
        std::printf("%d frame(s), mean latency %.2f ms, %.2f MB in, %.2f kB out, round trip %s\n", received,
                    received ? latency_sum_ms / received : 0.0, double(counters->bytes_in) / 1e6,
                    double(counters->bytes_out) / 1e3,
                    counters->last_rtt ? (std::to_string(double(counters->last_rtt->count()) / 1e6) + " ms").c_str() : "not measured");
    }
    if (ended && ended->error) {
        std::fprintf(stderr, "link ended with error: %s\n", ended->error->text.c_str());
        return 1;
    }
    return received == c.frames ? 0 : 1;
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
