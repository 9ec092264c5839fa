#pragma once
// GET /status (CONFIG.md §5): the gateway's counters as the operator's
// contract names them. Pure: figures in, JSON out.

#include <nlohmann/json.hpp>
#include <vector>

#include "common/config/cluster_config.hpp"
#include "gateway/gateway_stats.hpp"
#include "gateway/node_counters.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::gateway {

nlohmann::json status_json(const config::ClusterConfig& config, const GatewayStats& gateway, const std::vector<NodeCounters>& nodes);

}  // namespace hrr::gateway
