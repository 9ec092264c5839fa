#pragma once
// GET /status (CONFIG.md §5): the gateway's counters as the operator's
// contract names them. Pure: figures in, JSON out.

#include <nlohmann/json.hpp>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "gateway/gateway_core.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::gateway {

struct NodeStatus {
    int rank = 0;
    std::uint64_t tiles_sent = 0, bytes_sent = 0, frames_sent = 0, frames_dropped = 0;
    std::optional<protocol::cluster::NodeStats> reported;  // what the node said last (about once a second)
};

nlohmann::json status_json(const config::ClusterConfig& config, const GatewayStats& gateway, const std::vector<NodeStatus>& nodes);

}  // namespace hrr::gateway
