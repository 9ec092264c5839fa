#include "gateway/status/metrics_text.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <iterator>

namespace hrr::gateway {

namespace {

// One metric family: its HELP and TYPE lines, then its samples.
class MetricsWriter {
public:
    void family(const char* name, const char* type, const char* help) {
        fmt::format_to(std::back_inserter(text_), "# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
    }
    void sample(std::string_view name, double value, std::string_view labels = {}) {
        if (!labels.empty()) fmt::format_to(std::back_inserter(text_), "{}{{{}}} ", name, labels);
        else fmt::format_to(std::back_inserter(text_), "{} ", name);
        if (std::isnan(value)) text_ += "NaN\n";
        else if (std::isinf(value)) text_ += value > 0 ? "+Inf\n" : "-Inf\n";
        else fmt::format_to(std::back_inserter(text_), "{}\n", value);
    }
    void one(const char* name, const char* type, const char* help, double value) {
        family(name, type, help);
        sample(name, value);
    }
    std::string take() { return std::move(text_); }

private:
    std::string text_;
};

}  // namespace

std::string metrics_text(const GatewayStats& g, const std::vector<NodeCounters>& nodes) {
    MetricsWriter m;
    m.one("hrr_uptime_seconds", "gauge", "Seconds since the gateway started.", g.uptime_s);
    m.family("hrr_link_state", "gauge", "1 for the remote link's current state (connecting, up, down), 0 for the others.");
    for (LinkState s : {LinkState::connecting, LinkState::up, LinkState::down})
        m.sample("hrr_link_state", g.link.state == s ? 1 : 0, fmt::format("state=\"{}\"", to_string(s)));
    m.one("hrr_link_bytes_in_total", "counter", "Bytes received from the remote on the wire (TLS included).", double(g.link.bytes_in));
    m.one("hrr_link_bytes_out_total", "counter", "Bytes sent to the remote on the wire (TLS included).", double(g.link.bytes_out));
    m.one("hrr_link_connects_total", "counter", "Links to the remote established since start.", double(g.link.connects));
    m.one("hrr_link_failed_attempts_total", "counter", "Connections that ended before the remote's HELLO (TLS refused, cut, silent, garbage).",
          double(g.link.failed_attempts));
    m.one("hrr_link_refused_total", "counter", "Listening: connections turned away while the link was up.", double(g.link.refused));
    m.one("hrr_link_queued_out_bytes", "gauge", "Bytes the gateway has written to the link that the socket has not yet taken.",
          double(g.link.queued_out_bytes));
    m.family("hrr_link_bandwidth_in_bits_per_second", "gauge", "Bits a second received from the remote, over the window.");
    m.sample("hrr_link_bandwidth_in_bits_per_second", g.bandwidth_in_bps_1s, "window=\"1s\"");
    m.sample("hrr_link_bandwidth_in_bits_per_second", g.bandwidth_in_bps_10s, "window=\"10s\"");
    m.one("hrr_link_rtt_seconds", "gauge", "Round-trip time of the last heartbeat (NaN before the first).",
          g.link.rtt_ms ? *g.link.rtt_ms / 1000 : std::nan(""));

    m.one("hrr_frames_requested_total", "counter", "VIEW_REQUESTs sent.", double(g.requested));
    m.one("hrr_frames_received_total", "counter", "FRAME_BEGINs received.", double(g.frames.received));
    m.one("hrr_frames_complete_total", "counter", "Frames whose FRAME_END and every tile arrived.", double(g.frames.complete));
    m.one("hrr_frames_cut_off_total", "counter", "Frames begun and never ended (the link went down): never shown.", double(g.frames.cut_off));
    m.one("hrr_frames_spoiled_total", "counter", "Requests settled by a later frame without a frame of their own.", double(g.spoiled));
    m.one("hrr_requests_in_flight_limit", "gauge", "The bound on requests in flight: remote.requests_in_flight, or what \"auto\" makes of it now.",
          double(g.in_flight_limit));
    m.one("hrr_frames_held_back_total", "counter", "Ticks at which a request was due and held: a display node's queue was full.",
          double(g.held_back));
    m.one("hrr_frames_per_second", "gauge", "Complete remote frames a second, over the last 10 s.", g.frames_per_s);

    const char* latency = "hrr_request_latency_seconds";
    m.family(latency, "histogram", "Request sent to that frame complete at the gateway.");
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < LatencyHistogram::bounds_ms.size(); ++i) {
        cumulative += g.latency_histogram.counts[i];
        m.sample("hrr_request_latency_seconds_bucket", double(cumulative), fmt::format("le=\"{}\"", LatencyHistogram::bounds_ms[i] / 1000));
    }
    m.sample("hrr_request_latency_seconds_bucket", double(g.latency_histogram.count), "le=\"+Inf\"");
    m.sample("hrr_request_latency_seconds_sum", g.latency_histogram.sum_ms / 1000);
    m.sample("hrr_request_latency_seconds_count", double(g.latency_histogram.count));

    m.one("hrr_tiles_received_total", "counter", "TILE messages on the link, one per layer, flag-only ones included.", double(g.frames.tiles));
    m.one("hrr_tiles_left_out_total", "counter", "TILEs flagged background or unchanged, plus TILEs routed to no node.", double(g.tiles_left_out));
    m.family("hrr_tile_coded_bytes_total", "counter", "Bytes of tile data as they came over the link, tiles with pixels only.");
    m.sample("hrr_tile_coded_bytes_total", double(g.color_bytes.coded), "layer=\"color\"");
    m.sample("hrr_tile_coded_bytes_total", double(g.depth_bytes.coded), "layer=\"depth\"");
    m.family("hrr_tile_raw_bytes_total", "counter", "Bytes of the same tiles as raw pixels (4 bytes each): raw / coded is the compression.");
    m.sample("hrr_tile_raw_bytes_total", double(g.color_bytes.raw), "layer=\"color\"");
    m.sample("hrr_tile_raw_bytes_total", double(g.depth_bytes.raw), "layer=\"depth\"");

    m.one("hrr_tracking_datagrams_total", "counter", "Tracking datagrams received.", double(g.tracking.datagrams));
    m.one("hrr_tracking_dropped_total", "counter", "Tracking datagrams dropped (did not parse, or the pose failed its checks).",
          double(g.tracking.dropped));
    m.one("hrr_tracking_stale_total", "counter", "Times the tracked pose went stale.", double(g.tracking.stale));
    m.one("hrr_tracking_foreign_total", "counter", "Tracking datagrams dropped for coming from a source not in tracking.allowed_sources.",
          double(g.tracking.foreign));
    m.one("hrr_wand_tracked", "gauge", "1 while the wand is tracked.", g.navigation.wand.tracked ? 1 : 0);
    m.one("hrr_navigation_grabbing", "gauge", "1 while the grab button holds the scene to the wand.", g.navigation.grabbing ? 1 : 0);
    m.family("hrr_navigation_offset_metres", "gauge", "Where navigation has put the scene's origin in the room (N · scene.to_room), per axis.");
    for (const auto& [axis, index] : {std::pair{"x", 12}, std::pair{"y", 13}, std::pair{"z", 14}})
        m.sample("hrr_navigation_offset_metres", g.navigation.to_room[std::size_t(index)], fmt::format("axis=\"{}\"", axis));
    m.one("hrr_refresh_total", "counter", "Lossless refresh requests sent (views.refresh).", double(g.refresh.count));
    m.one("hrr_refresh_skipped_total", "counter", "Still periods whose refresh was skipped: the link could not bring it within max_s.",
          double(g.refresh.skipped));
    if (const auto& motion = g.motion_to_photon) {
        m.family("hrr_motion_to_photon_seconds", "summary",
                 "A tracking datagram that moved the head or the scene arrives to the last node's swap drawn with it (last 1000).");
        if (motion->p50) m.sample("hrr_motion_to_photon_seconds", *motion->p50 / 1000, "quantile=\"0.5\"");
        if (motion->p99) m.sample("hrr_motion_to_photon_seconds", *motion->p99 / 1000, "quantile=\"0.99\"");
        m.sample("hrr_motion_to_photon_seconds_sum", motion->sum_ms / 1000);
        m.sample("hrr_motion_to_photon_seconds_count", double(motion->samples));
    }
    m.one("hrr_remote_parameters", "gauge", "Parameters the remote announced (PARAMETER_INFO).", double(g.parameters.size()));

    struct NodeFamily {
        const char* name;
        const char* type;
        const char* help;
        double (*value)(const NodeCounters&);
    };
    static const NodeFamily node_families[] = {
        {"hrr_node_tiles_sent_total", "counter", "TILE messages handed to the node's queue.", [](const NodeCounters& n) { return double(n.tiles_sent); }},
        {"hrr_node_tiles_resent_total", "counter", "UNCHANGED tiles the node did not hold from its frame before, sent as their last content.",
         [](const NodeCounters& n) { return double(n.tiles_resent); }},
        {"hrr_node_tiles_left_out_total", "counter", "TILE messages of the node's frames routed only to other nodes, or to none.",
         [](const NodeCounters& n) { return double(n.tiles_left_out); }},
        {"hrr_node_bytes_sent_total", "counter", "Bytes handed to MPI for the node.", [](const NodeCounters& n) { return double(n.bytes_sent); }},
        {"hrr_node_frames_sent_total", "counter", "Frame marks handed to MPI for the node.", [](const NodeCounters& n) { return double(n.frames_sent); }},
        {"hrr_node_frames_dropped_total", "counter", "Whole frames not sent to the node because its own queue was full.",
         [](const NodeCounters& n) { return double(n.frames_dropped); }},
        {"hrr_node_frames_withheld_total", "counter", "Whole frames not sent to the node because another node's queue was full.",
         [](const NodeCounters& n) { return double(n.frames_withheld); }},
        {"hrr_node_queue_frames", "gauge", "Frames in the gateway's queue for the node, the one going out included.",
         [](const NodeCounters& n) { return double(n.queue_frames); }},
        {"hrr_node_queue_bytes", "gauge", "Bytes in the gateway's queue for the node, not yet handed to MPI.",
         [](const NodeCounters& n) { return double(n.queue_bytes); }},
        {"hrr_node_held_frames", "gauge", "Frames the node holds, as it last reported: complete ones kept and the one assembling (NaN before).",
         [](const NodeCounters& n) { return n.reported ? double(n.reported->frames_held) : std::nan(""); }},
        {"hrr_node_held_bytes", "gauge", "Bytes of the frames the node holds, as it last reported (NaN before).",
         [](const NodeCounters& n) { return n.reported ? double(n.reported->bytes_held) : std::nan(""); }},
        {"hrr_node_local_frames_per_second", "gauge", "The node's local frame rate, as it last reported (NaN before).",
         [](const NodeCounters& n) { return n.reported ? n.reported->local_fps : std::nan(""); }},
        {"hrr_node_swaps_total", "counter", "Swaps the node reported.", [](const NodeCounters& n) { return n.reported ? double(n.reported->swaps) : 0.0; }},
        {"hrr_node_late_swaps_total", "counter", "Swaps the node was later than display.swap_timeout_ms for.",
         [](const NodeCounters& n) { return n.reported ? double(n.reported->late_swaps) : 0.0; }},
        {"hrr_node_presented_frame", "gauge", "The gateway's number of the frame the node presents (0 before the first).",
         [](const NodeCounters& n) { return n.reported ? double(n.reported->presented_frame) : 0.0; }},
        {"hrr_node_reprojection_seconds", "gauge", "The node's last drawing of all its screens.",
         [](const NodeCounters& n) { return n.reported ? n.reported->reprojection_ms / 1000 : std::nan(""); }},
        {"hrr_node_hole_fraction", "gauge", "Fraction of the node's screen pixels that reprojection left as holes.",
         [](const NodeCounters& n) { return n.reported ? n.reported->hole_fraction : std::nan(""); }},
    };
    for (const NodeFamily& f : node_families) {
        m.family(f.name, f.type, f.help);
        for (const NodeCounters& n : nodes) m.sample(f.name, f.value(n), fmt::format("rank=\"{}\"", n.rank));
    }
    return m.take();
}

}  // namespace hrr::gateway
