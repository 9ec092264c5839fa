#include "gateway/in_flight_target.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hrr::gateway {

namespace {
bool usable(double seconds) { return std::isfinite(seconds) && seconds >= 0; }

double median(std::vector<double> v) {
    const auto middle = v.begin() + std::ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), middle, v.end());
    return *middle;
}

// A stage under a millisecond counts as one: a tiny frame must not ask for 16 on a LAN for nothing.
constexpr double least_stage_s = 1e-3;
}  // namespace

void InFlightTarget::frame(double server_s, double transfer_s) {
    if (!usable(server_s) || !usable(transfer_s)) return;
    frames_.push_back({server_s, transfer_s});
    if (frames_.size() > window) frames_.pop_front();
}

void InFlightTarget::round_trip(double rtt_s) {
    if (usable(rtt_s)) rtt_s_ = rtt_s_ ? std::min(*rtt_s_, rtt_s) : rtt_s;
}

InFlightTarget::Stages InFlightTarget::medians() const {
    std::vector<double> server, transfer;
    for (const Stages& s : frames_) server.push_back(s.server_s), transfer.push_back(s.transfer_s);
    return {median(std::move(server)), median(std::move(transfer))};
}

int InFlightTarget::target() const {
    if (frames_.empty()) return at_start;
    const Stages s = medians();
    const double slowest = std::max({s.server_s, s.transfer_s, least_stage_s});
    const double frames = std::ceil((rtt_s_.value_or(0) + s.server_s + s.transfer_s) / slowest - 1e-9);
    return int(std::clamp(frames, 1.0, double(most)));
}

std::chrono::nanoseconds InFlightTarget::spacing() const {
    if (frames_.empty()) return std::chrono::nanoseconds(0);
    const Stages s = medians();
    return std::chrono::nanoseconds(std::int64_t(spacing_margin * std::max({s.server_s, s.transfer_s, least_stage_s}) * 1e9));
}

}  // namespace hrr::gateway
