// The render server against peers that do not behave like a display system:
// idle and half-open connections, a request far over any budget, a client
// with the smallest legal max_payload, TLS peers that stall or speak
// plaintext, a client that reads slowly and one that stops reading. The
// misbehaving peers are raw sockets that write HRR/1 bytes by hand and read
// with a StreamDecoder of their own, so nothing of our Session helps them.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <boost/asio/ssl/stream.hpp>
#include <boost/asio/write.hpp>
#include <filesystem>
#include <unistd.h>

#include "protocol/message_codec.hpp"
#include "protocol/stream_decoder.hpp"
#include "protocol/tls.hpp"
#include "tests/support/raw_peer.hpp"
#include "tests/support/server_fixture.hpp"
#include "tests/support/test_client.hpp"
#include "tests/support/tls_certificates.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::remote;
using hrr::test::centred_view;
using hrr::test::ClientOptions;
using hrr::test::RawPeer;
using hrr::test::ServerFixture;
using hrr::test::TestClient;
namespace asio = boost::asio;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

ViewSpec small_view(std::uint16_t id = 0, int size = 32) {
    return centred_view(id, size, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100);
}

bool is_frame_end(const Message& m) { return std::holds_alternative<FrameEnd>(m); }

struct CappedServer : ServerFixture {
    CappedServer() { options.max_pending_connections = 4; }
};

struct TightServer : ServerFixture {
    TightServer() {
        options.write_timeout = 500ms;
        options.send_floor_bytes = 64 << 10;
    }
};

// The same for a reader that is slow but reads: a write timeout that a loaded 2-core machine cannot trip by
// descheduling the reader (it did, once, at 500 ms, under ctest -j2).
struct SlowReaderServer : ServerFixture {
    SlowReaderServer() {
        options.write_timeout = 2s;
        options.send_floor_bytes = 64 << 10;
    }
};


struct TlsServer : ServerFixture {
    test::TempDir dir{"hrr-admission-tls"};
    test::TestCertificate cert = test::make_self_signed_certificate(dir.path(), "localhost");
    TlsServer() {
        tls = make_tls_context({cert.certificate.string(), cert.private_key.string(), ""});
        options.handshake_timeout = 400ms;
    }
    ClientOptions tls_client() const {
        return {.ping = 0ms, .max_payload = default_max_payload, .tls = make_tls_context({"", "", cert.certificate.string()})};
    }
};

}  // namespace

TEST_F(ServerFixture, AnIdleConnectionDoesNotKeepTheDisplaySystemOut) {
    RawPeer idle(io, port());  // connects, says nothing
    const auto start = Clock::now();
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {small_view()}}});
    ASSERT_TRUE(client.wait_frames(1));
    EXPECT_LT(Clock::now() - start, 3s);
    EXPECT_EQ(server->counters().pending_connections, 1u) << "the idle one still waits for its HELLO";
}

TEST_F(CappedServer, ConnectionsWaitingForHelloAreCappedAndTheRestRefused) {
    std::vector<std::unique_ptr<RawPeer>> idle;
    for (int i = 0; i < 4; ++i) idle.push_back(std::make_unique<RawPeer>(io, port()));
    for (int tries = 0; tries < 100 && server->counters().pending_connections < 4; ++tries) std::this_thread::sleep_for(10ms);
    ASSERT_EQ(server->counters().pending_connections, 4u);
    RawPeer fifth(io, port());
    const auto error = fifth.read_error();
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::shutting_down);
    EXPECT_NE(error->text.find("waiting for their HELLO"), std::string::npos) << error->text;
    EXPECT_EQ(server->counters().connections_refused, 1u);
    idle.clear();  // they hang up: the slots free again
    for (int tries = 0; tries < 200 && server->counters().pending_connections > 0; ++tries) std::this_thread::sleep_for(10ms);
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {small_view()}}});
    EXPECT_TRUE(client.wait_frames(1));
}

TEST_F(ServerFixture, ARequestOverThePixelBudgetGetsError6AndTheNextClientIsServed) {
    {
        // 64 views of 16384² pixels: valid by PROTOCOL.md, 17 G pixels in all.
        RawPeer greedy(io, port());
        greedy.hello();
        ViewRequest huge{1, 0, -1, {}};
        for (std::uint16_t id = 0; id < 64; ++id) huge.views.push_back(centred_view(id, 16384, DepthConvention::standard, DepthRange::minus_one_to_one, 0.1, 100));
        greedy.send(huge);
        const auto start = Clock::now();
        const auto error = greedy.read_error();
        ASSERT_TRUE(error) << "no ERROR for a request over the budget";
        EXPECT_EQ(error->code, ErrorCode::value_out_of_range);
        EXPECT_NE(error->text.find("budget"), std::string::npos) << error->text;
        EXPECT_LT(Clock::now() - start, 3s);
    }
    EXPECT_EQ(server->counters().requests_over_budget, 1u);
    TestClient next(io, port(), {ViewRequest{1, 0, -1, {small_view()}}});
    EXPECT_TRUE(next.wait_frames(1));
}

TEST_F(ServerFixture, ASmallMaxPayloadGetsCompleteFramesInSmallerTiles) {
    RawPeer small(io, port());
    constexpr std::uint32_t limit = 64 << 10;  // the smallest legal max_payload
    small.hello(limit);
    CodecSettings raw;  // RGBA8 and F32, no entropy stage: 256 KiB a 256² tile
    raw.tile_size = 256;
    small.send(raw);
    const ViewSpec view = small_view(0, 300);
    small.send(ViewRequest{1, 0, -1, {view}});
    small.read_until(is_frame_end, 10s);
    ASSERT_EQ(small.ends.size(), 1u) << "no complete frame";
    ASSERT_FALSE(small.error_);
    const FrameView& fv = small.begins.at(0).views.at(0);
    EXPECT_GT(fv.tiles_x, 2) << "the grid says the tile size was cut";
    std::uint64_t pixels = 0;
    for (const Tile& t : small.tiles) {
        EXPECT_LE(32 + t.data.size(), limit) << "tile at (" << t.x << ", " << t.y << ")";
        EXPECT_TRUE(t.w % 16 == 0 || t.x + t.w == view.width);
        if (t.layer == Layer::color) pixels += std::uint64_t{t.w} * t.h;
    }
    EXPECT_EQ(pixels, 300u * 300u) << "every pixel arrived";
    EXPECT_EQ(small.ends[0].tile_count, small.tiles.size());
    EXPECT_EQ(server->counters().frames_with_smaller_tiles, 1u);
}

TEST_F(SlowReaderServer, AClientThatReadsAt1MBPerSecondKeepsItsLinkAndGetsTheNewestFrame) {
    RawPeer slow(io, port(), 32 << 10);
    slow.hello();
    CodecSettings raw;
    slow.send(raw);
    const ViewSpec view = small_view(0, 256);  // 512 KiB a frame
    std::uint64_t id = 0;
    // Requests far faster than the link can carry their frames, for about 3 s.
    const auto start = Clock::now();
    while (Clock::now() - start < 3s && !slow.closed_) {
        for (int burst = 0; burst < 4; ++burst) slow.send(ViewRequest{++id, 0, -1, {view}});
        slow.read_until(is_frame_end, 1s, 1e6);
    }
    ASSERT_FALSE(slow.closed_) << "the link died";
    ASSERT_FALSE(slow.error_) << slow.error_->text;
    const std::size_t frames_before = slow.ends.size();
    EXPECT_GE(frames_before, 2u);
    // Then it reads at full speed: the newest request gets its frame.
    slow.send(ViewRequest{++id, 0, -1, {view}});
    slow.read_until([&](const Message& m) { return std::holds_alternative<FrameEnd>(m) && slow.begins.back().request_id == id; }, 10s);
    ASSERT_FALSE(slow.closed_) << "the link died while the client read at full speed";
    ASSERT_FALSE(slow.begins.empty());
    EXPECT_EQ(slow.begins.back().request_id, id);
    const auto c = server->counters();
    const std::size_t frame_bytes = 256 * 256 * 8;
    EXPECT_LE(c.peak_queued_bytes, 4 * frame_bytes) << "the send queue stayed within a few frames";
    std::cout << "frames sent " << c.frames_sent << ", dropped " << c.frames_dropped << ", spoiled " << c.requests_spoiled
              << ", peak queue " << c.peak_queued_bytes << " bytes\n";
}

TEST_F(TightServer, APeerThatStopsReadingIsClosedAfterTheWriteTimeoutAndTheNextIsServed) {
    {
        RawPeer stuck(io, port(), 4096);  // a small receive buffer: the server's writes stall soon
        stuck.hello();
        stuck.send(CodecSettings{});
        stuck.send(ViewRequest{1, 0, -1, {small_view(0, 1024)}});  // 8 MiB of RGBA8 + F32
        // It never reads: once a write has waited for the write timeout, the server lets it go.
        const auto start = Clock::now();
        while (Clock::now() - start < 10s && !(server->counters().clients_served == 1 && !server->counters().has_client))
            std::this_thread::sleep_for(20ms);
        EXPECT_FALSE(server->counters().has_client) << "the stuck client still holds the slot";
        TestClient next(io, port(), {ViewRequest{1, 0, -1, {small_view()}}});
        EXPECT_TRUE(next.wait_frames(1)) << "the slot was not freed";
    }
}

TEST_F(TlsServer, AStalledTlsHandshakeDoesNotBlockTheRealClientAndTimesOutWithoutPlaintext) {
    RawPeer stalled(io, port());  // TCP connect, no ClientHello
    {
        TestClient client(io, port(), {ViewRequest{1, 0, -1, {small_view()}}}, tls_client());
        EXPECT_TRUE(client.wait_frames(1));
    }
    const auto bytes = stalled.bytes_until_closed(3s);
    ASSERT_TRUE(bytes) << "a stalled TLS handshake must be given up";
    EXPECT_TRUE(bytes->empty()) << "a TLS port answered a silent peer with " << bytes->size() << " bytes";
}

TEST_F(TlsServer, ASecondValidTlsClientGetsError11) {
    TestClient first(io, port(), {ViewRequest{1, 0, -1, {small_view()}}}, tls_client());
    ASSERT_TRUE(first.wait_frames(1));
    TestClient second(io, port(), {}, tls_client());
    const auto why = second.wait_closed();
    ASSERT_TRUE(why && why->error);
    EXPECT_EQ(why->error->code, ErrorCode::shutting_down);
    EXPECT_TRUE(why->sent_by_peer);
}

TEST_F(TlsServer, PlaintextAgainstTheTlsPortIsClosedAndTheServerGoesOn) {
    {
        RawPeer plain(io, port());
        plain.hello();
        const auto bytes = plain.bytes_until_closed(3s);
        ASSERT_TRUE(bytes) << "the TLS port did not hang up on plaintext";
        EXPECT_FALSE(bytes->size() >= 4 && std::equal(magic.begin(), magic.end(), bytes->begin())) << "HRR/1 in plaintext on a TLS port";
    }
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {small_view()}}}, tls_client());
    EXPECT_TRUE(client.wait_frames(1));
}

TEST_F(ServerFixture, TlsAgainstAPlainPortFailsCleanlyAndTheServerGoesOn) {
    const test::TempDir dir("hrr-admission-plain");
    const auto cert = test::make_self_signed_certificate(dir.path(), "localhost");
    {
        TestClient tls_client(io, port(), {}, {.ping = 0ms, .max_payload = default_max_payload,
                                               .tls = make_tls_context({"", "", cert.certificate.string()})});
        const auto why = tls_client.wait_closed();
        ASSERT_TRUE(why && why->error);
        EXPECT_EQ(why->error->code, ErrorCode::authentication_failed);
    }
    TestClient client(io, port(), {ViewRequest{1, 0, -1, {small_view()}}});
    EXPECT_TRUE(client.wait_frames(1));
}
