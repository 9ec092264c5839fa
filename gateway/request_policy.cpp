#include "gateway/request_policy.hpp"

#include <algorithm>
#include <cmath>

namespace hrr::gateway {

using namespace math;

bool RequestPolicy::pose_changed(const views::HeadPose& pose) const {
    return !last_pose_ || views::moved_beyond(last_pose_->head_to_room, pose.head_to_room, limits_.min_move_m, limits_.min_turn_deg);
}

bool RequestPolicy::has_news(const views::HeadPose& pose, std::uint64_t what_changes) const {
    return must_request_ || what_changes != last_changes_ || pose_changed(pose);
}

bool RequestPolicy::newest_timed_out(Clock::time_point now) const {
    return !outstanding_.empty() && now - outstanding_.back().sent > limits_.timeout;
}

bool RequestPolicy::should_request(const views::HeadPose& pose, std::uint64_t what_changes, Clock::time_point now) const {
    if (newest_timed_out(now)) return true;  // asked again under a new id, whatever is in flight
    if (int(outstanding_.size()) >= limits_.requests_in_flight) return false;
    if (next_allowed_ && now < *next_allowed_) return false;
    return has_news(pose, what_changes);
}

std::uint64_t RequestPolicy::sent(const views::HeadPose& pose, std::uint64_t what_changes, Clock::time_point now) {
    if (newest_timed_out(now)) {
        // The lost ones no longer hold a place in flight; a late frame still settles them.
        timed_out_ += outstanding_.size();
        outstanding_.clear();
    }
    // On schedule (sent less than a spacing after it was allowed: the ticks' rounding): the next is due a
    // spacing after that, not after now, so that ticks keep the spacing on average; after a pause, a spacing
    // after now. A tick is what paces a burst: at most one request goes out a tick.
    if (spacing_.count() > 0)
        next_allowed_ = next_allowed_ && now - *next_allowed_ < spacing_ ? *next_allowed_ + spacing_ : now + spacing_;
    else
        next_allowed_.reset();
    const std::uint64_t id = next_id_++;
    outstanding_.push_back({id, now});
    last_pose_ = pose;
    last_changes_ = what_changes;
    must_request_ = false;
    return id;
}

std::optional<std::chrono::nanoseconds> RequestPolicy::frame_complete(std::uint64_t request_id, Clock::time_point now) {
    const auto answered = std::find_if(outstanding_.begin(), outstanding_.end(), [&](const Outstanding& o) { return o.id == request_id; });
    if (answered == outstanding_.end()) {
        // Settled already, or timed out: still settles whatever is older.
        const std::size_t before = outstanding_.size();
        std::erase_if(outstanding_, [&](const Outstanding& o) { return o.id < request_id; });
        spoiled_ += before - outstanding_.size();
        return std::nullopt;
    }
    const auto latency = std::chrono::duration_cast<std::chrono::nanoseconds>(now - answered->sent);
    spoiled_ += std::size_t(answered - outstanding_.begin());
    outstanding_.erase(outstanding_.begin(), answered + 1);
    return latency;
}

void RequestPolicy::link_reset() {
    outstanding_.clear();
    next_allowed_.reset();
    must_request_ = true;
}

}  // namespace hrr::gateway
