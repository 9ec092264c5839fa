#include "gateway/gateway_stats.hpp"

#include <algorithm>

namespace hrr::gateway {

void LatencyHistogram::add(double ms) {
    const auto bucket = std::lower_bound(bounds_ms.begin(), bounds_ms.end(), ms) - bounds_ms.begin();
    ++counts[std::size_t(bucket)];
    ++count;
    sum_ms += ms;
}

}  // namespace hrr::gateway
