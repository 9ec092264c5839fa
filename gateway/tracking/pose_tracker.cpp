#include "gateway/tracking/pose_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "common/math/camera.hpp"
#include "common/net/host_port.hpp"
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

views::WandState scripted_wand(const config::InteractionConfig& interaction, double seconds) {
    const auto& steps = interaction.script;
    if (steps.empty()) return {};
    double total = 0;
    for (const auto& s : steps) total += s.for_s;
    double t = std::max(0.0, seconds);
    if (interaction.script_repeat) t = std::fmod(t, total);
    const config::WandScriptStep* step = &steps.back();
    for (const auto& s : steps) {
        if (t < s.for_s) {
            step = &s;
            break;
        }
        t -= s.for_s;
    }
    const Mat4 pose = multiply(translation(step->position[0], step->position[1], step->position[2]),
                               multiply(rotation_about({0, 0, 0}, {0, 1, 0}, step->yaw_deg), rotation_about({0, 0, 0}, {1, 0, 0}, step->pitch_deg)));
    return views::WandState{true, pose, step->buttons, step->axes};
}

PoseTracker::PoseTracker(const config::TrackingConfig& tracking, const config::InteractionConfig& interaction, Clock::time_point start)
    : config_(tracking), interaction_(interaction), start_(start), last_good_(views::static_head(tracking)), last_good_at_(start) {}

bool PoseTracker::datagrams_in_use() const { return config_.source == TrackingSource::dtrack || config_.source == TrackingSource::json; }

bool PoseTracker::allowed(std::string_view source) const {
    if (config_.allowed_sources.empty()) return true;
    return std::any_of(config_.allowed_sources.begin(), config_.allowed_sources.end(),
                       [&](const std::string& a) { return same_ip_address(a, source); });
}

bool PoseTracker::on_datagram(std::string_view datagram, std::string_view source, Clock::time_point now, std::string* why) {
    if (!datagrams_in_use()) return false;
    ++counters_.datagrams;
    if (!allowed(source)) {
        ++counters_.dropped;
        ++counters_.foreign;
        if (why) *why = "from " + std::string(source) + ", which tracking.allowed_sources does not list";
        return false;
    }
    std::string reason;
    std::optional<Mat4> pose;
    std::optional<views::WandState> wand;
    bool untracked = false;
    bool bad = false;
    // The wand in the room: W = tracker_to_room · tracked pose · wand_to_pointer.
    auto pointer_of = [&](const Mat4& tracked) { return multiply(to_room(config_.tracker_to_room, tracked), interaction_.wand_to_pointer); };
    if (config_.source == TrackingSource::dtrack) {
        const auto frame = parse_dtrack(datagram, &reason);
        bad = !frame;
        if (frame) {
            untracked = true;  // until the head body shows up with a quality ≥ 0
            for (const DtrackBody& b : frame->bodies) {
                if (b.id != config_.head_body || b.quality < 0) continue;
                untracked = false;
                pose = checked_pose(b.rotation, {b.position_mm[0] / 1000, b.position_mm[1] / 1000, b.position_mm[2] / 1000}, &reason);
                bad = bad || !pose;
            }
            for (const DtrackFlystick& f : frame->flysticks) {
                if (f.body.id != interaction_.wand_body) continue;
                views::WandState w;
                w.buttons = f.buttons.empty() ? 0 : f.buttons[0];
                w.axes = {f.controllers.size() > 0 ? f.controllers[0] : 0.0, f.controllers.size() > 1 ? f.controllers[1] : 0.0};
                if (f.body.quality >= 0) {  // an untracked stick's rotation is not checked
                    const Vec3 p{f.body.position_mm[0] / 1000, f.body.position_mm[1] / 1000, f.body.position_mm[2] / 1000};
                    const auto tracked = checked_pose(f.body.rotation, p, &reason);
                    if (!tracked) bad = true;
                    else w = views::WandState{true, pointer_of(*tracked), w.buttons, w.axes};
                }
                wand = w;
            }
        }
    } else if (const auto poses = parse_json_poses(datagram, &reason)) {
        pose = poses->head;
        if (poses->wand) {
            const JsonWand& j = *poses->wand;
            wand = views::WandState{j.pose.has_value(), j.pose ? pointer_of(*j.pose) : Mat4(identity()), j.buttons, j.axes};
        }
    } else {
        bad = true;
    }
    if (bad) {
        ++counters_.dropped;
        if (why) *why = reason;
        return false;
    }
    // A deflected joystick flies N on with every datagram, the same as the last or not.
    const auto flying = [](const views::WandState& w) { return views::without_dead_zone(w.axes[0]) != 0 || views::without_dead_zone(w.axes[1]) != 0; };
    last_moved_ = wand && (wand != last_wand_ || flying(*wand));
    if (wand) {
        last_wand_ = wand;
        last_wand_at_ = now;
        if (wand->tracked) wand_samples_.add(now, wand->pointer_to_room);
        else wand_samples_.clear();
    }
    if (untracked) {
        head_samples_.clear();  // an occluded head is not flown on by its last velocity
        if (why) *why = "head body " + std::to_string(config_.head_body) + " not tracked in this frame";
        return wand.has_value();  // not a bad datagram: the head pose just goes stale
    }
    const views::HeadPose good{to_room(config_.tracker_to_room, *pose)};
    last_moved_ = last_moved_ || good.head_to_room != last_good_.head_to_room;
    last_good_ = good;
    last_good_at_ = now;
    head_samples_.add(now, good.head_to_room);
    was_stale_ = false;
    return true;
}

namespace {
// tracking.predict_ms past `now`.
PoseTracker::Clock::time_point ahead_of(PoseTracker::Clock::time_point now, const config::TrackingConfig& t) {
    return now + std::chrono::duration_cast<PoseTracker::Clock::duration>(std::chrono::duration<double, std::milli>(t.predict_ms));
}
// A prediction the pose checks would take (§4: finite, within 1 km), else the pose as it was.
Mat4 predicted_or(const std::optional<Mat4>& predicted, const Mat4& pose) {
    return predicted && within_room_limit(*predicted) ? *predicted : pose;
}
}  // namespace

views::WandState PoseTracker::wand(Clock::time_point now) const {
    if (!interaction_.script.empty()) {  // the pose ahead by predict_ms, its buttons and joystick as they are now
        views::WandState w = scripted_wand(interaction_, std::chrono::duration<double>(now - start_).count());
        w.pointer_to_room = scripted_wand(interaction_, std::chrono::duration<double>(ahead_of(now, config_) - start_).count()).pointer_to_room;
        return w;
    }
    if (!last_wand_ || now - last_wand_at_ > std::chrono::milliseconds(config_.timeout_ms)) return {};
    views::WandState w = *last_wand_;
    if (config_.predict_ms > 0 && w.tracked) w.pointer_to_room = predicted_or(wand_samples_.at(ahead_of(now, config_)), w.pointer_to_room);
    return w;
}

views::HeadPose PoseTracker::head(Clock::time_point now) {
    switch (config_.source) {
        case TrackingSource::fixed: return views::static_head(config_);
        case TrackingSource::scripted: return scripted_head(config_, std::chrono::duration<double>(ahead_of(now, config_) - start_).count());
        default: break;
    }
    const bool is_stale = stale(now);
    if (is_stale && !was_stale_) ++counters_.stale;
    was_stale_ = is_stale;
    if (config_.predict_ms > 0 && !is_stale) return {predicted_or(head_samples_.at(ahead_of(now, config_)), last_good_.head_to_room)};
    return last_good_;
}

bool PoseTracker::stale(Clock::time_point now) const {
    if (!datagrams_in_use()) return false;
    return now - last_good_at_ > std::chrono::milliseconds(config_.timeout_ms);
}

}  // namespace hrr::gateway::tracking
