// GET /metrics in Prometheus' text format (CONFIG.md §5): hrr_ names, counters as _total, latency as
// a cumulative histogram in seconds. (The job test parses it with python3-prometheus-client.)
#include <gtest/gtest.h>

#include <sstream>

#include "gateway/status/metrics_text.hpp"

using namespace hrr::gateway;

namespace {

// "name{labels} value" lines, by their name and labels.
std::map<std::string, std::string> samples(const std::string& text) {
    std::map<std::string, std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        const auto space = line.rfind(' ');
        out[line.substr(0, space)] = line.substr(space + 1);
    }
    return out;
}

}  // namespace

TEST(MetricsText, CountersGaugesAndTheLatencyHistogram) {
    GatewayStats g;
    g.link.state = LinkState::up;
    g.link.bytes_in = 123456789;
    g.link.connects = 2;
    g.frames.complete = 7;
    for (double ms : {3.0, 12.0, 12.0, 40.0, 4000.0}) g.latency_histogram.add(ms);
    NodeCounters node;
    node.rank = 1;
    node.tiles_sent = 42;
    const std::string text = metrics_text(g, {node});
    const auto s = samples(text);
    EXPECT_EQ(s.at("hrr_link_bytes_in_total"), "123456789");
    EXPECT_EQ(s.at("hrr_link_connects_total"), "2");
    EXPECT_EQ(s.at("hrr_frames_complete_total"), "7");
    EXPECT_EQ(s.at("hrr_link_state{state=\"up\"}"), "1");
    EXPECT_EQ(s.at("hrr_link_state{state=\"down\"}"), "0");
    EXPECT_EQ(s.at("hrr_link_rtt_seconds"), "NaN") << "no heartbeat answered yet";
    EXPECT_EQ(s.at("hrr_request_latency_seconds_bucket{le=\"0.005\"}"), "1");
    EXPECT_EQ(s.at("hrr_request_latency_seconds_bucket{le=\"0.02\"}"), "3");
    EXPECT_EQ(s.at("hrr_request_latency_seconds_bucket{le=\"2.5\"}"), "4");
    EXPECT_EQ(s.at("hrr_request_latency_seconds_bucket{le=\"+Inf\"}"), "5");
    EXPECT_EQ(s.at("hrr_request_latency_seconds_count"), "5");
    EXPECT_NEAR(std::stod(s.at("hrr_request_latency_seconds_sum")), 4.067, 1e-9);
    EXPECT_EQ(s.at("hrr_node_tiles_sent_total{rank=\"1\"}"), "42");
    EXPECT_EQ(s.at("hrr_node_local_frames_per_second{rank=\"1\"}"), "NaN") << "the node has not reported";
    EXPECT_NE(text.find("# TYPE hrr_request_latency_seconds histogram"), std::string::npos);
    EXPECT_NE(text.find("# TYPE hrr_link_bytes_in_total counter"), std::string::npos);
    for (const auto& [name, value] : s) EXPECT_EQ(name.rfind("hrr_", 0), 0u) << name;
}
