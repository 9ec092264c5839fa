#include "gateway/in_flight_target.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hrr::gateway {

void InFlightTarget::frame(double server_s, double transfer_s) {
    if (!std::isfinite(server_s) || !std::isfinite(transfer_s) || server_s < 0 || transfer_s < 0) return;
    frames_.push_back({server_s, transfer_s});
    if (frames_.size() > window) frames_.pop_front();
}

namespace {
double median(std::vector<double> v) {
    const auto middle = v.begin() + std::ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), middle, v.end());
    return *middle;
}
}  // namespace

int InFlightTarget::target(std::optional<double> rtt_s) const {
    if (frames_.empty()) return at_start;
    std::vector<double> server, transfer;
    for (const Sample& s : frames_) server.push_back(s.server_s), transfer.push_back(s.transfer_s);
    const double work = median(std::move(server)), on_link = median(std::move(transfer));
    const double rtt = rtt_s && std::isfinite(*rtt_s) ? std::max(0.0, *rtt_s) : 0.0;
    // A stage under a millisecond is taken as one: a tiny frame must not ask for 16 on a LAN for nothing.
    const double slowest = std::max({work, on_link, 1e-3});
    const double frames = std::ceil((rtt + work + on_link) / slowest - 1e-9);
    return int(std::clamp(frames, 1.0, double(most)));
}

}  // namespace hrr::gateway
