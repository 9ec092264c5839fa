// The status endpoint over real loopback HTTP: answers, bad requests get 400,
// oversized ones 413, and the server goes on; the JSON has CONFIG.md §5's fields.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <thread>

#include "gateway/status/status_json.hpp"
#include "gateway/status/status_server.hpp"
#include "tests/support/cave_config.hpp"
#include "tests/support/http_exchange.hpp"

using namespace hrr;
using namespace hrr::gateway;
namespace asio = boost::asio;

namespace {

struct Endpoint {
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> guard = asio::make_work_guard(io);
    StatusServer server{io, HostPort{"127.0.0.1", 0}, [](const HttpRequest& r) {
                            if (r.target == "/status") return HttpReply{200, "application/json", "{\"method\": \"" + r.method + "\"}", {}};
                            return HttpReply{404, "application/json", "{}", {}};
                        }};
    std::thread thread;
    Endpoint() {
        server.start();
        thread = std::thread([this] { io.run(); });
    }
    ~Endpoint() {
        asio::post(io, [this] { server.stop(); });
        guard.reset();
        io.stop();
        thread.join();
    }
    std::string ask(const std::string& request) { return test::http_exchange(server.port(), request); }
};

}  // namespace

TEST(StatusServer, AnswersAndRefusesBadRequestsWithoutStopping) {
    Endpoint e;
    const auto ok = e.ask("GET /status HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_NE(ok.find("HTTP/1.1 200"), std::string::npos) << ok;
    EXPECT_NE(ok.find("{\"method\": \"GET\"}"), std::string::npos) << ok;
    EXPECT_NE(e.ask("GET /nowhere HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").find("HTTP/1.1 404"), std::string::npos);
    EXPECT_NE(e.ask("GARBAGE\r\n\r\n").find("HTTP/1.1 400"), std::string::npos);
    EXPECT_NE(e.ask("POST /status HTTP/1.1\r\nHost: x\r\nContent-Length: 999999999\r\n\r\n").find("HTTP/1.1 413"), std::string::npos);
    EXPECT_NE(e.ask("GET /status HTTP/1.1\r\nHost: x\r\nX-Long: " + std::string(20000, 'a') + "\r\n\r\n").find("HTTP/1.1 413"), std::string::npos);
    EXPECT_NE(e.ask("GET /status HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").find("HTTP/1.1 200"), std::string::npos) << "still serving";
}

TEST(StatusServer, SlowClientsHoldingEveryConnectionDoNotLockTheOperatorOut) {
    Endpoint e;
    // 100 connections that send half a request line and then nothing: more than the endpoint's 64.
    asio::io_context client;  // before the sockets: they go first
    std::vector<asio::ip::tcp::socket> slow;
    for (int i = 0; i < 100; ++i) {
        auto& s = slow.emplace_back(client);
        s.connect({asio::ip::make_address("127.0.0.1"), e.server.port()});
        boost::system::error_code ignored;
        asio::write(s, asio::buffer(std::string_view("GET /sta")), ignored);
    }
    for (int i = 0; i < 3; ++i) {
        const auto ok = e.ask("GET /status HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
        EXPECT_NE(ok.find("HTTP/1.1 200"), std::string::npos) << "the slowest waiter made room: " << ok;
    }
    // Those still open are the newest: the endpoint closed the ones that had waited longest.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the closes are done by now
    std::size_t closed = 0;
    for (auto& s : slow) {
        s.non_blocking(true);
        char byte;
        boost::system::error_code ec;
        s.read_some(asio::buffer(&byte, 1), ec);
        if (ec && ec != asio::error::would_block) ++closed;
    }
    // 36 closed to let the last slow ones in, one more for the first answer (the others found its room).
    EXPECT_GE(closed, 100u - 64u + 1u) << "at most 64 open at once";
    EXPECT_LE(closed, 100u - 64u + 3u);
}

TEST(StatusJson, HasTheFieldsOfTheOperatorsContract) {
    const auto c = test::valid_config(test::cave_json());
    GatewayStats g;
    g.link.state = LinkState::up;
    g.link.bytes_in = 1234;
    g.link.connects = 1;
    g.frames.complete = 7;
    g.requested = 9;
    g.tiles_left_out = 3;
    g.link.queued_out_bytes = 96;
    protocol::cluster::NodeStats said;
    said.frames_held = 4;
    said.bytes_held = 3u << 20;
    const auto j = status_json(c, g, {NodeCounters{1, 10, 3, 4, 1000, 7, 0, 5, 0, 0, std::nullopt}, NodeCounters{3, 20, 0, 0, 2000, 7, 1, 0, 2, 640, said}});
    for (const char* key : {"uptime_s", "layout", "link", "frames", "latency_ms", "tiles", "tracking", "nodes"}) EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["link"]["state"], "up");
    EXPECT_EQ(j["link"]["bytes_in"], 1234);
    EXPECT_TRUE(j["link"]["bandwidth_in_bps"].contains("1s") && j["link"]["bandwidth_in_bps"].contains("10s"));
    EXPECT_EQ(j["frames"]["requested"], 9);
    EXPECT_EQ(j["frames"]["complete"], 7);
    EXPECT_EQ(j["tiles"]["left_out"], 3);
    EXPECT_EQ(j["nodes"][1]["screens"], nlohmann::json::array({"right"}));
    EXPECT_EQ(j["nodes"][1]["frames_dropped"], 1);
    EXPECT_EQ(j["nodes"][0]["frames_withheld"], 5) << "not sent to it for another node's full queue";
    EXPECT_EQ(j["nodes"][0]["tiles_left_out"], 4) << "left out per node, beside the gateway's total";
    EXPECT_EQ(j["nodes"][0]["tiles_resent"], 3) << "UNCHANGED tiles the node did not hold, sent whole";
    // The queues between the processes: the link's send queue, the gateway's per node, the node's store.
    EXPECT_EQ(j["link"]["queued_out_bytes"], 96);
    EXPECT_EQ(j["nodes"][1]["queue"], (nlohmann::json{{"frames", 2}, {"bytes", 640}}));
    EXPECT_EQ(j["nodes"][1]["held"], (nlohmann::json{{"frames", 4}, {"bytes", 3u << 20}}));
    EXPECT_TRUE(j["nodes"][0]["held"].is_null()) << "not reported yet";
    for (const char* key : {"rank", "screens", "tiles_sent", "bytes_sent", "frames_sent", "frames_dropped", "local_fps", "swaps", "presented_frame",
                            "late_swaps"})
        EXPECT_TRUE(j["nodes"][0].contains(key)) << key;
}
