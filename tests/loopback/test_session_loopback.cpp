// Sessions over real loopback sockets, plain and TLS: a whole frame, PING/PONG,
// a garbage peer that gets its ERROR while the listener keeps serving,
// timeouts, and a connector that waits for its peer. Every wait is bounded.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <fcntl.h>
#include <unistd.h>
#include <sys/resource.h>
#include <sys/socket.h>

#include <atomic>
#include <future>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "protocol/endpoint.hpp"
#include "protocol/session.hpp"
#include "protocol/tls.hpp"
#include "tests/support/protocol_samples.hpp"
#include "tests/support/tls_certificates.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr::protocol;
using namespace hrr::test;
namespace asio = boost::asio;
using namespace std::chrono_literals;

namespace {

constexpr auto patience = 10s;  // far beyond what loopback needs; a hang fails instead of blocking CI

struct EventLoop {
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> guard = asio::make_work_guard(io);
    std::thread thread{[this] { io.run(); }};
    ~EventLoop() {
        guard.reset();
        io.stop();
        thread.join();
    }
};

SessionOptions options(Role role, std::chrono::milliseconds ping = 0ms) {
    SessionOptions o;
    o.hello = Hello{role, 1, 1, all_codecs_mask, default_max_payload, role == Role::server ? "test-server" : "test-client"};
    o.ping_interval = ping;
    o.handshake_timeout = 2s;
    o.idle_timeout = 5s;
    return o;
}

// A server that answers each VIEW_REQUEST with a frame of `tiles` raw tiles.
// Its sessions may close after the test let go of it, so what their handlers
// touch lives in a shared state, and the destructor waits until the listener
// has stopped on the I/O thread: no handler can reach a destroyed server.
struct TestServer {
    struct Shared {
        std::mutex mutex;
        std::promise<CloseReason> first_close;
        bool first_close_set = false;
    };
    EventLoop& loop;
    std::shared_ptr<asio::ssl::context> tls;
    std::shared_ptr<Listener> listener;
    std::shared_ptr<Shared> shared = std::make_shared<Shared>();
    std::chrono::milliseconds handshake_timeout = 2s;
    std::chrono::milliseconds idle_timeout = 5s;
    TimerService* timers = nullptr;  // the sessions' clock: the steady one unless a test gives its own

    explicit TestServer(EventLoop& l, std::shared_ptr<asio::ssl::context> context = nullptr) : loop(l), tls(std::move(context)) {
        listener = std::make_shared<Listener>(loop.io, HostPort{"127.0.0.1", 0}, [this](asio::ip::tcp::socket socket) {
            auto o = options(Role::server);
            o.handshake_timeout = handshake_timeout;
            o.idle_timeout = idle_timeout;
            o.timers = timers;
            auto session = Session::create(std::move(socket), tls, true, o);
            session->on_message([](Session& s, Message&& m) {
                if (auto* r = std::get_if<ViewRequest>(&m)) {
                    const ViewSpec& view = r->views.front();
                    s.send(frame_for(r->request_id, r->request_id, view, 2, 1));
                    s.send(raw_color_tile(r->request_id, view.view_id, 0, 0, 32, 32));
                    s.send(raw_color_tile(r->request_id, view.view_id, 32, 0, 32, 32));
                    s.send(FrameEnd{r->request_id, 2, 1.0f, 0.5f, 0.25f});
                }
            });
            session->on_closed([shared = shared](Session&, const CloseReason& why) {
                std::lock_guard lock(shared->mutex);
                if (!shared->first_close_set) {
                    shared->first_close_set = true;
                    shared->first_close.set_value(why);
                }
            });
            session->start();
        });
        listener->start();
    }
    ~TestServer() {
        std::promise<void> stopped;
        asio::post(loop.io, [l = listener, &stopped] {
            l->stop();
            stopped.set_value();
        });
        stopped.get_future().wait_for(patience);
    }
    std::future<CloseReason> first_close() { return shared->first_close.get_future(); }
    std::uint16_t port() const { return listener->port(); }
};

struct ClientResult {
    int tiles = 0;
    std::optional<FrameEnd> end;
    std::optional<Hello> server_hello;
    CloseReason close;
    SessionCounters counters;
};

// Connects, requests one frame, waits for it (and one PONG), then says BYE.
std::future<ClientResult> run_client(EventLoop& loop, std::uint16_t port, std::shared_ptr<asio::ssl::context> tls,
                                     std::chrono::milliseconds ping = 0ms, std::string server_name = "") {
    auto promise = std::make_shared<std::promise<ClientResult>>();
    auto result = std::make_shared<ClientResult>();
    auto connector = std::make_shared<Connector>(
        loop.io, HostPort{"127.0.0.1", port}, 50ms, 5s,
        [&loop, tls, promise, result, ping, server_name](asio::ip::tcp::socket socket) {
            auto o = options(Role::client, ping);
            o.tls_server_name = server_name;
            auto session = Session::create(std::move(socket), tls, false, o);
            session->on_message([result, ping](Session& s, Message&& m) {
                if (auto* h = std::get_if<Hello>(&m)) {
                    result->server_hello = *h;
                    s.send(ViewRequest{7, 99, -1, {simple_view(4, 64, 32)}});
                } else if (std::holds_alternative<Tile>(m)) {
                    ++result->tiles;
                } else if (auto* e = std::get_if<FrameEnd>(&m)) {
                    result->end = *e;
                    if (ping.count() == 0) s.close();
                    else s.send(Variant{"wait for a pong", true});  // keep talking until the RTT is known
                }
            });
            session->on_closed([promise, result](Session& s, const CloseReason& why) {
                result->close = why;
                result->counters = s.counters();
                promise->set_value(*result);
            });
            session->start();
            if (ping.count() > 0) {
                auto timer = std::make_shared<asio::steady_timer>(loop.io, ping * 4);
                timer->async_wait([session, timer](const boost::system::error_code&) { session->close(); });
            }
        },
        [promise](const std::string& why) { promise->set_exception(std::make_exception_ptr(std::runtime_error(why))); });
    asio::post(loop.io, [connector] { connector->start(); });
    return promise->get_future();
}

// Reads what a server said to a raw peer: its HELLO, then its ERROR.
std::optional<Error> error_sent_to(asio::ip::tcp::socket& socket) {
    StreamDecoder decoder;
    std::vector<std::uint8_t> buffer(4096);
    boost::system::error_code ec;
    while (true) {
        const std::size_t n = socket.read_some(asio::buffer(buffer), ec);
        if (ec) return std::nullopt;
        std::span<const std::uint8_t> input(buffer.data(), n);
        while (!input.empty()) {
            auto step = decoder.decode(input);
            if (auto* m = std::get_if<Message>(&step))
                if (auto* e = std::get_if<Error>(m)) return *e;
            if (std::holds_alternative<ProtocolError>(step)) return std::nullopt;
        }
    }
}

asio::ip::tcp::socket raw_connect(asio::io_context& io, std::uint16_t port) {
    asio::ip::tcp::socket socket(io);
    socket.connect({asio::ip::make_address("127.0.0.1"), port});
    return socket;
}

}  // namespace

TEST(SessionLoopback, WholeFrameOverPlainTcp) {
    EventLoop loop;
    TestServer server(loop);
    auto future = run_client(loop, server.port(), nullptr);
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    const ClientResult r = future.get();
    ASSERT_TRUE(r.server_hello);
    EXPECT_EQ(r.server_hello->software, "test-server");
    EXPECT_EQ(r.tiles, 2);
    ASSERT_TRUE(r.end);
    EXPECT_EQ(r.end->tile_count, 2u);
    EXPECT_FALSE(r.close.error) << r.close.error->text;
    EXPECT_GT(r.counters.bytes_in, 2u * 32 * 32 * 4);
    auto server_close = server.first_close();
    ASSERT_EQ(server_close.wait_for(patience), std::future_status::ready);
    const CloseReason why = server_close.get();
    EXPECT_FALSE(why.error);
    EXPECT_TRUE(why.sent_by_peer);  // the client said BYE
}

TEST(SessionLoopback, PingPongMeasuresRoundTrip) {
    EventLoop loop;
    TestServer server(loop);
    auto future = run_client(loop, server.port(), nullptr, 40ms);
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    const ClientResult r = future.get();
    ASSERT_TRUE(r.counters.last_rtt);
    EXPECT_GT(r.counters.last_rtt->count(), 0);
    EXPECT_LT(*r.counters.last_rtt, 1s);
}

TEST(SessionLoopback, WholeFrameOverTls) {
    const hrr::test::TempDir temp("hrr-tls");
    const auto& dir = temp.path();
    const auto cert = make_self_signed_certificate(dir, "localhost");
    EventLoop loop;
    TestServer server(loop, make_tls_context({cert.certificate, cert.private_key, ""}));
    auto future = run_client(loop, server.port(), make_tls_context({"", "", cert.certificate}));
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    const ClientResult r = future.get();
    EXPECT_EQ(r.tiles, 2);
    EXPECT_FALSE(r.close.error);
}

TEST(SessionLoopback, TlsChecksTheServersNameWhenOneIsGiven) {
    const hrr::test::TempDir temp("hrr-tls-name");
    const auto& dir = temp.path();
    const auto cert = make_self_signed_certificate(dir, "localhost");
    EventLoop loop;
    TestServer server(loop, make_tls_context({cert.certificate, cert.private_key, ""}));
    auto right = run_client(loop, server.port(), make_tls_context({"", "", cert.certificate}), 0ms, "localhost");
    ASSERT_EQ(right.wait_for(patience), std::future_status::ready);
    EXPECT_EQ(right.get().tiles, 2);
    auto wrong = run_client(loop, server.port(), make_tls_context({"", "", cert.certificate}), 0ms, "render.example.org");
    ASSERT_EQ(wrong.wait_for(patience), std::future_status::ready);
    const ClientResult r = wrong.get();
    ASSERT_TRUE(r.close.error) << "a trusted certificate for another name";
    EXPECT_EQ(r.close.error->code, ErrorCode::authentication_failed);
}

TEST(SessionLoopback, TlsWithAnUntrustedServerFailsAuthentication) {
    const hrr::test::TempDir temp("hrr-tls-bad");
    const auto& dir = temp.path();
    const auto server_cert = make_self_signed_certificate(dir / "a", "localhost");
    const auto other_ca = make_self_signed_certificate(dir / "b", "someone-else");
    EventLoop loop;
    TestServer server(loop, make_tls_context({server_cert.certificate, server_cert.private_key, ""}));
    auto future = run_client(loop, server.port(), make_tls_context({"", "", other_ca.certificate}));
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    const ClientResult r = future.get();
    ASSERT_TRUE(r.close.error);
    EXPECT_EQ(r.close.error->code, ErrorCode::authentication_failed);
    EXPECT_EQ(r.tiles, 0);
}

TEST(SessionLoopback, PlainClientAgainstTlsServerGetsNothing) {
    const hrr::test::TempDir temp("hrr-tls-plain");
    const auto& dir = temp.path();
    const auto cert = make_self_signed_certificate(dir, "localhost");
    EventLoop loop;
    TestServer server(loop, make_tls_context({cert.certificate, cert.private_key, ""}));
    auto future = run_client(loop, server.port(), nullptr);
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    EXPECT_TRUE(future.get().close.error);
    auto server_close = server.first_close();
    ASSERT_EQ(server_close.wait_for(patience), std::future_status::ready);
    const auto why = server_close.get();
    ASSERT_TRUE(why.error);
    EXPECT_EQ(why.error->code, ErrorCode::authentication_failed);
}

TEST(SessionLoopback, GarbagePeerGetsBadMagicAndTheListenerKeepsServing) {
    EventLoop loop;
    TestServer server(loop);
    auto socket = raw_connect(loop.io, server.port());
    const std::string garbage = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
    asio::write(socket, asio::buffer(garbage));
    const auto error = error_sent_to(socket);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::bad_magic);
    auto future = run_client(loop, server.port(), nullptr);
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    EXPECT_EQ(future.get().tiles, 2);
}

TEST(SessionLoopback, AnnouncedHugePayloadGetsError4) {
    EventLoop loop;
    TestServer server(loop);
    auto socket = raw_connect(loop.io, server.port());
    auto hello = encode(Hello{Role::client, 1, 1, all_codecs_mask, default_max_payload, "raw"}, 0);
    auto huge = encode(Ping{}, 1);
    huge.resize(header_size);
    huge[8] = huge[9] = huge[10] = huge[11] = 0xff;
    hello.insert(hello.end(), huge.begin(), huge.end());
    asio::write(socket, asio::buffer(hello));
    const auto error = error_sent_to(socket);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::payload_too_large);
}

TEST(SessionLoopback, SilentPeerTimesOutWithError10) {
    EventLoop loop;
    TestServer server(loop);
    server.handshake_timeout = 200ms;
    auto socket = raw_connect(loop.io, server.port());
    const auto start = std::chrono::steady_clock::now();
    const auto error = error_sent_to(socket);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::timeout);
    EXPECT_LT(std::chrono::steady_clock::now() - start, patience);
}

// The timeouts on a clock the test moves: the defaults (10 s for HELLO, 15 s of silence) in no time. Every
// other timer the sessions arm (a write's 20 s) ends later than the one tested, whenever it is armed.
TEST(SessionLoopback, TheHandshakeTimeoutRunsOnTheSessionsClock) {
    ManualTimerService clock;  // before the loop: it outlives the sessions the loop ends
    EventLoop loop;
    TestServer server(loop);
    server.timers = &clock;
    server.handshake_timeout = 10s;
    server.idle_timeout = 15s;
    auto socket = raw_connect(loop.io, server.port());
    auto closed = server.first_close();
    ASSERT_TRUE(clock.wait_until_waiting(1, patience)) << "the server's session never armed its handshake timer";
    clock.advance(9999ms);
    EXPECT_EQ(closed.wait_for(0ms), std::future_status::timeout) << "closed before the handshake timeout";
    clock.advance(1ms);
    const auto error = error_sent_to(socket);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::timeout);
    EXPECT_NE(error->text.find("within 10000 ms"), std::string::npos) << error->text;
}

TEST(SessionLoopback, APeerSilentForTheIdleTimeoutIsClosedWithError10) {
    ManualTimerService clock;  // before the loop: it outlives the sessions the loop ends
    EventLoop loop;
    TestServer server(loop);  // no heartbeats: after its HELLO it says nothing unasked
    auto o = options(Role::client);
    o.idle_timeout = 15s;
    o.timers = &clock;
    std::promise<void> hello;
    std::promise<CloseReason> closed;
    auto socket = raw_connect(loop.io, server.port());
    auto session = Session::create(std::move(socket), nullptr, false, o);
    session->on_message([&hello](Session&, Message&& m) {
        if (std::holds_alternative<Hello>(m)) hello.set_value();
    });
    session->on_closed([&closed](Session&, const CloseReason& why) { closed.set_value(why); });
    session->start();
    ASSERT_EQ(hello.get_future().wait_for(patience), std::future_status::ready);
    ASSERT_TRUE(clock.wait_until_waiting(1, patience)) << "the idle timer was not armed";
    auto ended = closed.get_future();
    clock.advance(14s);
    EXPECT_EQ(ended.wait_for(0ms), std::future_status::timeout) << "closed before the idle timeout";
    clock.advance(1s);
    ASSERT_EQ(ended.wait_for(patience), std::future_status::ready);
    const CloseReason why = ended.get();
    ASSERT_TRUE(why.error);
    EXPECT_EQ(why.error->code, ErrorCode::timeout);
    EXPECT_FALSE(why.sent_by_peer);
}

TEST(SessionLoopback, MessageBeforeHelloGetsError7) {
    EventLoop loop;
    TestServer server(loop);
    auto socket = raw_connect(loop.io, server.port());
    asio::write(socket, asio::buffer(encode(BoundsRequest{}, 0)));
    const auto error = error_sent_to(socket);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::unexpected_message);
}

TEST(SessionLoopback, ConnectorWaitsForItsPeer) {
    EventLoop loop;
    // Find a free port, then leave it closed while the client starts dialling.
    std::uint16_t port = 0;
    {
        asio::ip::tcp::acceptor probe(loop.io, {asio::ip::make_address("127.0.0.1"), 0});
        port = probe.local_endpoint().port();
    }
    auto future = run_client(loop, port, nullptr);
    ASSERT_EQ(future.wait_for(300ms), std::future_status::timeout);  // nobody there yet
    auto listener = std::make_shared<Listener>(loop.io, HostPort{"127.0.0.1", port}, [&](asio::ip::tcp::socket socket) {
        auto session = Session::create(std::move(socket), nullptr, true, options(Role::server));
        session->on_message([](Session& s, Message&& m) {
            if (auto* r = std::get_if<ViewRequest>(&m)) {
                s.send(frame_for(1, r->request_id, r->views.front(), 1, 1));
                s.send(FrameEnd{1, 0, 0, 0, 0});
            }
        });
        session->start();
    });
    listener->start();
    ASSERT_EQ(future.wait_for(patience), std::future_status::ready);
    EXPECT_TRUE(future.get().end);
    asio::post(loop.io, [listener] { listener->stop(); });
}

namespace {
double process_cpu_seconds() {
    rusage r{};
    ::getrusage(RUSAGE_SELF, &r);
    return double(r.ru_utime.tv_sec + r.ru_stime.tv_sec) + 1e-6 * double(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}
}  // namespace

TEST(Listener, OutOfFileDescriptorsItBacksOffInsteadOfSpinningAndRecovers) {
    EventLoop loop;
    std::atomic<int> accepted{0};
    std::vector<asio::ip::tcp::socket> kept;  // on the I/O thread only
    auto listener = std::make_shared<Listener>(loop.io, HostPort{"127.0.0.1", 0}, [&](asio::ip::tcp::socket s) {
        kept.push_back(std::move(s));
        ++accepted;
    });
    listener->start();
    rlimit original{};
    ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &original), 0);
    // UBSan's type checks may need a file descriptor (they read the process's maps): the logger is
    // checked once now, and nothing is formatted while the limit holds.
    spdlog::warn("this test runs the process out of file descriptors on purpose");
    const auto level = spdlog::get_level();
    spdlog::set_level(spdlog::level::off);
    // Room for three more descriptors only, the client sockets below: the accepted side gets none.
    // Gaps among the open descriptors are filled first, since new ones take the lowest free number.
    std::vector<int> fillers;
    int next = ::open("/dev/null", O_RDONLY);
    while (next >= 0 && next < 64) {
        fillers.push_back(next);
        next = ::open("/dev/null", O_RDONLY);
    }
    ASSERT_GE(next, 0);
    ::close(next);
    // The highest descriptor in use: the last filler, unless something above it is open.
    int highest = next - 1;
    for (int fd = next; fd < 4096; ++fd)
        if (::fcntl(fd, F_GETFD) != -1) highest = fd;
    for (int fd = next; fd < highest; ++fd)
        if (::fcntl(fd, F_GETFD) == -1) fillers.push_back(::open("/dev/null", O_RDONLY));
    rlimit tight = original;
    tight.rlim_cur = rlim_t(highest + 1 + 3);
    ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &tight), 0);
    std::vector<asio::ip::tcp::socket> clients;
    for (int i = 0; i < 3; ++i) {
        asio::ip::tcp::socket c(loop.io);
        boost::system::error_code ec;
        c.connect({asio::ip::make_address("127.0.0.1"), listener->port()}, ec);
        if (!ec) clients.push_back(std::move(c));
    }
    ASSERT_GE(clients.size(), 2u) << "the test could not open its client sockets";
    std::this_thread::sleep_for(100ms);
    EXPECT_LT(accepted.load(), int(clients.size())) << "no descriptor ran out: the test proves nothing";
    const double cpu_before = process_cpu_seconds();
    std::this_thread::sleep_for(500ms);
    const double cpu = process_cpu_seconds() - cpu_before;
    EXPECT_LT(cpu, 0.2) << "the listener spins on accept errors";
    ::setrlimit(RLIMIT_NOFILE, &original);
    spdlog::set_level(level);
    for (int fd : fillers) ::close(fd);
    // Descriptors are back: the connections still in the backlog are accepted.
    for (int tries = 0; tries < 300 && accepted.load() < int(clients.size()); ++tries) std::this_thread::sleep_for(10ms);
    EXPECT_EQ(accepted.load(), int(clients.size()));
    std::promise<void> stopped;
    asio::post(loop.io, [&] {
        listener->stop();
        kept.clear();
        stopped.set_value();
    });
    stopped.get_future().wait();
}

TEST(SessionLoopback, AMessageOverThePeersMaxPayloadIsRefusedAndTheLinkStaysUp) {
    EventLoop loop;
    std::promise<std::shared_ptr<Session>> accepted;
    auto listener = std::make_shared<Listener>(loop.io, HostPort{"127.0.0.1", 0}, [&](asio::ip::tcp::socket socket) {
        auto session = Session::create(std::move(socket), nullptr, true, options(Role::server));
        session->on_message([](Session& s, Message&& m) {
            if (!std::holds_alternative<Hello>(m)) return;
            Tile big = raw_color_tile(1, 0, 0, 0, 160, 160);  // 100 KiB of RGBA8: over the client's 64 KiB
            s.send(big);
            s.send(Bounds{{1, 2, 3}, 4, 5});  // and the link goes on
        });
        session->start();
        accepted.set_value(session);
    });
    listener->start();
    auto socket = raw_connect(loop.io, listener->port());
    std::vector<std::uint8_t> hello;
    ASSERT_FALSE(encode_message(Hello{Role::client, 1, 1, all_codecs_mask, min_max_payload, "small"}, 0, hello));
    asio::write(socket, asio::buffer(hello));
    auto server = accepted.get_future().get();
    StreamDecoder decoder;
    std::vector<Message> received;
    std::vector<std::uint8_t> buffer(65536);
    timeval five_seconds{5, 0};  // a bounded wait: a missing BOUNDS fails the test instead of hanging it
    ::setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &five_seconds, sizeof five_seconds);
    auto has_bounds = [&] { return std::any_of(received.begin(), received.end(), [](const Message& m) { return std::holds_alternative<Bounds>(m); }); };
    while (!has_bounds()) {
        boost::system::error_code ec;
        const std::size_t n = socket.read_some(asio::buffer(buffer), ec);
        ASSERT_FALSE(ec) << ec.message();
        std::span<const std::uint8_t> input(buffer.data(), n);
        while (!input.empty())
            if (auto step = decoder.decode(input); std::holds_alternative<Message>(step)) received.push_back(std::get<Message>(std::move(step)));
    }
    EXPECT_TRUE(std::none_of(received.begin(), received.end(), [](const Message& m) { return std::holds_alternative<Error>(m) || std::holds_alternative<Tile>(m); }));
    EXPECT_TRUE(server->is_open());
    EXPECT_EQ(server->counters().refused_oversize, 1u);
    server->close();
    asio::post(loop.io, [listener] { listener->stop(); });
}
