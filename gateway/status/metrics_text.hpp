#pragma once
// GET /metrics (CONFIG.md §5): the gateway's figures in Prometheus' text
// format 0.0.4 — `hrr_` names, counters ending in `_total`, base units
// (seconds, bytes, bits), request→frame latency as a histogram. Pure:
// figures in, text out.

#include <string>
#include <vector>

#include "gateway/gateway_stats.hpp"
#include "gateway/node_counters.hpp"

namespace hrr::gateway {

std::string metrics_text(const GatewayStats& gateway, const std::vector<NodeCounters>& nodes);

}  // namespace hrr::gateway
