#include "views/pose_prediction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace hrr::views {

namespace {

using Mat3 = std::array<double, 9>;  // row-major
using V3 = std::array<double, 3>;

Mat3 rotation_of(const math::Mat4& m) {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r[std::size_t(3 * i + j)] = math::at(m, i, j);
    return r;
}

Mat3 times(const Mat3& a, const Mat3& b) {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[std::size_t(3 * i + j)] += a[std::size_t(3 * i + k)] * b[std::size_t(3 * k + j)];
    return r;
}

Mat3 transposed(const Mat3& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

// The axis-angle vector of a rotation (|v| = the angle, radians); nullopt near half a turn, where the axis is ill-defined.
std::optional<V3> log_of(const Mat3& r) {
    const double cos_angle = std::clamp((r[0] + r[4] + r[8] - 1) / 2, -1.0, 1.0);
    const double angle = std::acos(cos_angle);
    if (angle > 3.0) return std::nullopt;
    const V3 skew{(r[7] - r[5]) / 2, (r[2] - r[6]) / 2, (r[3] - r[1]) / 2};
    const double s = std::sin(angle);
    const double k = angle < 1e-8 ? 1.0 : angle / s;
    return V3{k * skew[0], k * skew[1], k * skew[2]};
}

// Rodrigues: the rotation of axis-angle vector v.
Mat3 exp_of(const V3& v) {
    const double angle = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double a = angle < 1e-12 ? 1.0 : std::sin(angle) / angle, b = angle < 1e-12 ? 0.5 : (1 - std::cos(angle)) / (angle * angle);
    const Mat3 k{0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0};
    const Mat3 k2 = times(k, k);
    Mat3 r{1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (std::size_t i = 0; i < 9; ++i) r[i] += a * k[i] + b * k2[i];
    return r;
}

}  // namespace

void PosePredictor::add(Clock::time_point t, const math::Mat4& pose) {
    if (!samples_.empty() && t < samples_.back().t) return;
    samples_.push_back({t, pose});
    while (samples_.size() > max_samples || (samples_.size() > 2 && t - samples_.front().t > window)) samples_.pop_front();
}

std::optional<math::Mat4> PosePredictor::at(Clock::time_point t) const {
    if (samples_.size() < 2) return std::nullopt;
    const Sample& newest = samples_.back();
    const Mat3 newest_inverse = transposed(rotation_of(newest.pose));
    std::vector<double> taus;
    std::vector<std::array<double, 6>> values;  // position, then rotation relative to the newest
    for (const Sample& s : samples_) {
        if (newest.t - s.t > window) continue;
        const auto r = log_of(times(newest_inverse, rotation_of(s.pose)));
        if (!r) return std::nullopt;
        taus.push_back(std::chrono::duration<double>(s.t - newest.t).count());
        values.push_back({math::at(s.pose, 0, 3), math::at(s.pose, 1, 3), math::at(s.pose, 2, 3), (*r)[0], (*r)[1], (*r)[2]});
    }
    if (taus.size() < 2) return std::nullopt;
    double tau_mean = 0;
    for (double tau : taus) tau_mean += tau / double(taus.size());
    double spread = 0;
    for (double tau : taus) spread += (tau - tau_mean) * (tau - tau_mean);
    if (!(spread > 0)) return std::nullopt;
    const double ahead = std::min(std::chrono::duration<double>(t - newest.t).count(), std::chrono::duration<double>(max_ahead).count());
    std::array<double, 6> predicted{};
    for (std::size_t k = 0; k < 6; ++k) {
        double mean = 0, covariance = 0;
        for (std::size_t i = 0; i < taus.size(); ++i) mean += values[i][k] / double(taus.size());
        for (std::size_t i = 0; i < taus.size(); ++i) covariance += (taus[i] - tau_mean) * (values[i][k] - mean);
        const double slope = covariance / spread;
        predicted[k] = mean + slope * (ahead - tau_mean);
    }
    const Mat3 rotation = times(rotation_of(newest.pose), exp_of({predicted[3], predicted[4], predicted[5]}));
    math::Mat4 m = math::identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) math::at(m, i, j) = rotation[std::size_t(3 * i + j)];
        math::at(m, i, 3) = predicted[std::size_t(i)];
    }
    if (!math::all_finite(m)) return std::nullopt;
    return m;
}

}  // namespace hrr::views
