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

double InFlightTarget::Stages::slowest() const { return std::max({render_s, encode_s, transfer_s, least_stage_s}); }

void InFlightTarget::frame(double render_s, double encode_s, double transfer_s) {
    if (!usable(render_s) || !usable(encode_s) || !usable(transfer_s)) return;
    frames_.push_back({render_s, encode_s, transfer_s});
    if (frames_.size() > window) frames_.pop_front();
}

void InFlightTarget::round_trip(double rtt_s) {
    if (usable(rtt_s)) rtt_s_ = rtt_s_ ? std::min(*rtt_s_, rtt_s) : rtt_s;
}

InFlightTarget::Stages InFlightTarget::medians() const {
    std::vector<double> render, encode, transfer;
    for (const Stages& s : frames_) render.push_back(s.render_s), encode.push_back(s.encode_s), transfer.push_back(s.transfer_s);
    return {median(std::move(render)), median(std::move(encode)), median(std::move(transfer))};
}

int InFlightTarget::target() const {
    if (frames_.empty()) return at_start;
    const Stages s = medians();
    const double frames = std::ceil((rtt_s_.value_or(0) + s.round_without_rtt()) / s.slowest() - 1e-9);
    return int(std::clamp(frames, 1.0, double(most)));
}

std::chrono::nanoseconds InFlightTarget::spacing() const {
    if (frames_.empty()) return std::chrono::nanoseconds(0);
    return std::chrono::nanoseconds(std::int64_t(spacing_margin * medians().slowest() * 1e9));
}

}  // namespace hrr::gateway
