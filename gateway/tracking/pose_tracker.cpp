#include "gateway/tracking/pose_tracker.hpp"

#include <cmath>

#include "common/math/camera.hpp"
#include "gateway/tracking/dtrack_parser.hpp"
#include "gateway/tracking/json_pose_parser.hpp"
#include "gateway/tracking/pose_check.hpp"

namespace hrr::gateway::tracking {

using namespace math;
using config::TrackingSource;

views::HeadPose scripted_head(const config::TrackingConfig& t, double seconds) {
    const double phase = 2 * M_PI * seconds / t.script_period_s;
    Vec3 p = t.head;
    if (t.script_path == config::ScriptPath::orbit) {
        p[0] += t.script_radius_m * std::sin(phase);
        p[2] += t.script_radius_m * (std::cos(phase) - 1);  // starts at tracking.head
    } else {
        p[0] += t.script_radius_m * std::sin(phase);
    }
    return {multiply(translation(p[0], p[1], p[2]), rotation_about({0, 0, 0}, {0, 1, 0}, t.head_yaw_deg))};
}

PoseTracker::PoseTracker(const config::TrackingConfig& tracking, Clock::time_point start)
    : config_(tracking), start_(start), last_good_(views::static_head(tracking)), last_good_at_(start) {}

bool PoseTracker::on_datagram(std::string_view datagram, Clock::time_point now, std::string* why) {
    if (config_.source != TrackingSource::dtrack && config_.source != TrackingSource::json) return false;
    ++counters_.datagrams;
    std::string reason;
    std::optional<Mat4> pose;
    bool untracked = false;
    if (config_.source == TrackingSource::dtrack) {
        if (const auto frame = parse_dtrack(datagram, &reason)) {
            untracked = true;  // until the head body shows up with a quality ≥ 0
            for (const DtrackBody& b : frame->bodies) {
                if (b.id != config_.head_body || b.quality < 0) continue;
                untracked = false;
                pose = checked_pose(b.rotation, {b.position_mm[0] / 1000, b.position_mm[1] / 1000, b.position_mm[2] / 1000}, &reason);
            }
        }
    } else if (const auto poses = parse_json_poses(datagram, &reason)) {
        pose = poses->head;
    }
    if (untracked) {
        if (why) *why = "head body " + std::to_string(config_.head_body) + " not tracked in this frame";
        return false;  // not a bad datagram: the pose just goes stale
    }
    if (!pose) {
        ++counters_.dropped;
        if (why) *why = reason;
        return false;
    }
    last_good_ = {to_room(config_.tracker_to_room, *pose)};
    last_good_at_ = now;
    was_stale_ = false;
    return true;
}

views::HeadPose PoseTracker::head(Clock::time_point now) {
    switch (config_.source) {
        case TrackingSource::fixed: return views::static_head(config_);
        case TrackingSource::scripted: return scripted_head(config_, std::chrono::duration<double>(now - start_).count());
        default: break;
    }
    const bool is_stale = stale(now);
    if (is_stale && !was_stale_) ++counters_.stale;
    was_stale_ = is_stale;
    return last_good_;
}

bool PoseTracker::stale(Clock::time_point now) const {
    if (config_.source != TrackingSource::dtrack && config_.source != TrackingSource::json) return false;
    return now - last_good_at_ > std::chrono::milliseconds(config_.timeout_ms);
}

}  // namespace hrr::gateway::tracking
