#include "gateway/motion_to_photon.hpp"

#include <algorithm>

namespace hrr::gateway {

MotionToPhoton::MotionToPhoton(std::vector<int> display_ranks) {
    for (int rank : display_ranks) newest_swap_[rank] = 0;
}

void MotionToPhoton::ticked(std::uint64_t tick, std::span<const Clock::time_point> arrivals) {
    if (arrivals.empty() || newest_swap_.empty()) return;
    std::lock_guard lock(mutex_);
    for (const Clock::time_point arrived : arrivals) {
        if (waiting_.size() >= max_waiting) {
            waiting_.pop_front();
            ++abandoned_;
        }
        waiting_.push_back({tick, arrived});
    }
}

void MotionToPhoton::swapped(int rank, std::uint64_t tick, Clock::time_point now) {
    std::lock_guard lock(mutex_);
    const auto it = newest_swap_.find(rank);
    if (it == newest_swap_.end() || tick <= it->second) return;
    it->second = tick;
    std::uint64_t all_swapped = it->second;  // the newest tick every node still running has swapped
    for (const auto& [r, newest] : newest_swap_)
        if (!done_.contains(r)) all_swapped = std::min(all_swapped, newest);
    while (!waiting_.empty() && waiting_.front().tick <= all_swapped) {
        samples_ms_.push_back(std::max(0.0, std::chrono::duration<double, std::milli>(now - waiting_.front().arrived).count()));
        sum_ms_ += samples_ms_.back();
        if (samples_ms_.size() > window) samples_ms_.pop_front();
        ++samples_;
        waiting_.pop_front();
    }
    while (!waiting_.empty() && now - waiting_.front().arrived > max_wait) {
        waiting_.pop_front();
        ++abandoned_;
    }
}

void MotionToPhoton::node_done(int rank) {
    std::lock_guard lock(mutex_);
    done_.insert(rank);
}

MotionToPhoton::Figures MotionToPhoton::figures() const {
    std::lock_guard lock(mutex_);
    Figures f;
    f.samples = samples_;
    f.abandoned = abandoned_;
    f.sum_ms = sum_ms_;
    if (samples_ms_.empty()) return f;
    std::vector<double> sorted(samples_ms_.begin(), samples_ms_.end());
    std::sort(sorted.begin(), sorted.end());
    f.p50 = percentile_of_sorted(sorted, 0.5);
    f.p99 = percentile_of_sorted(sorted, 0.99);
    return f;
}

bool MotionToPhoton::waiting() const {
    std::lock_guard lock(mutex_);
    return !waiting_.empty();
}

double percentile_of_sorted(std::span<const double> sorted, double fraction) {
    const auto index = std::size_t(double(sorted.size()) * std::clamp(fraction, 0.0, 1.0));
    return sorted[std::min(sorted.size() - 1, index)];
}

}  // namespace hrr::gateway
