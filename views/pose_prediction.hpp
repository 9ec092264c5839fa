#pragma once
// tracking.predict_ms (CONFIG.md §3): a tracked pose extrapolated a little ahead, so that the views a tick
// plans are those of where the head (or wand) will be when its frame is shown. A least-squares line through
// the samples of the last 50 ms — the position, and the rotation as axis-angle relative to the newest
// sample — evaluated at the time asked for. No clock: the caller passes the times.

#include <chrono>
#include <cstddef>
#include <deque>
#include <optional>

#include "common/math/mat4.hpp"

namespace hrr::views {

class PosePredictor {
public:
    using Clock = std::chrono::steady_clock;
    static constexpr std::chrono::milliseconds window{50};
    static constexpr std::size_t max_samples = 64;
    // No pose is extrapolated further than this past the newest sample: a tracker that paused is not flown on.
    static constexpr std::chrono::milliseconds max_ahead{150};

    // A rigid pose (rotation and translation) at `t`; samples come in time order (an older one is ignored).
    void add(Clock::time_point t, const math::Mat4& pose);
    void clear() { samples_.clear(); }
    // The pose at `t`: nullopt with fewer than two samples within `window` of the newest, samples at one
    // instant, a rotation faster than half a turn within the window, or a result that is not finite.
    std::optional<math::Mat4> at(Clock::time_point t) const;

private:
    struct Sample {
        Clock::time_point t;
        math::Mat4 pose;
    };
    std::deque<Sample> samples_;
};

}  // namespace hrr::views
