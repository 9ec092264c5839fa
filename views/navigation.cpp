#include "views/navigation.hpp"

#include <algorithm>
#include <cmath>

#include "common/math/camera.hpp"

namespace hrr::views {

using namespace math;

namespace {
// The inverse of a rigid transform, exact: the rotation's transpose, the translation taken back.
Mat4 rigid_inverse(const Mat4& m) {
    Mat4 r = identity();
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) at(r, row, col) = at(m, col, row);
    for (int row = 0; row < 3; ++row) at(r, row, 3) = -(at(r, row, 0) * m[12] + at(r, row, 1) * m[13] + at(r, row, 2) * m[14]);
    return r;
}
}  // namespace

Vec3 pointing_of(const Mat4& pointer_to_room) { return unit(Vec3{-pointer_to_room[8], -pointer_to_room[9], -pointer_to_room[10]}); }

double without_dead_zone(double axis) { return std::isfinite(axis) && std::abs(axis) >= 0.1 ? std::clamp(axis, -1.0, 1.0) : 0.0; }

Navigation::Navigation(const config::InteractionConfig& interaction) : config_(interaction) {}

void Navigation::reset() {
    n_ = identity();
    if (grab_held_) {
        n0_ = identity();
        if (last_wand_) w0_inverse_ = rigid_inverse(*last_wand_);
    }
}

void Navigation::step(double dt_s, const Vec3& eyes_middle, const WandState& wand) {
    const double dt = std::isfinite(dt_s) ? std::clamp(dt_s, 0.0, max_tick_s) : 0.0;
    last_wand_ = wand.tracked ? std::optional(wand.pointer_to_room) : std::nullopt;
    const bool reset_now = held(config_.reset_button, wand);
    if (reset_now && !reset_held_) reset();
    reset_held_ = reset_now;
    const bool grab_now = held(config_.grab_button, wand);
    if (!grab_now) grab_based_ = false;
    grab_held_ = grab_now;
    if (grab_now) grab(wand);
    else fly(dt, eyes_middle, wand);
    keep_rigid();
}

void Navigation::grab(const WandState& wand) {
    if (!wand.tracked) {
        grab_based_ = false;  // N stays; the grab goes on from wherever the wand is seen again
        return;
    }
    if (!grab_based_) {
        w0_inverse_ = rigid_inverse(wand.pointer_to_room);
        n0_ = n_;
        grab_based_ = true;
    }
    n_ = multiply(wand.pointer_to_room, multiply(w0_inverse_, n0_));
}

void Navigation::fly(double dt, const Vec3& eyes_middle, const WandState& wand) {
    if (config_.navigation == config::NavigationMode::none || dt == 0.0) return;
    const double c0 = without_dead_zone(wand.axes[0]), c1 = without_dead_zone(wand.axes[1]);
    if (c1 != 0.0 && wand.tracked) {
        Vec3 w = pointing_of(wand.pointer_to_room);
        bool moves = true;
        if (config_.navigation == config::NavigationMode::walk) {
            w[1] = 0.0;
            const double horizontal = norm(w);
            moves = horizontal >= 1e-6;
            if (moves) w = (1.0 / horizontal) * w;
        }
        // The viewer moves along w: the scene the other way.
        const double distance = -c1 * config_.speed_mps * dt;
        if (moves) n_ = multiply(translation(distance * w[0], distance * w[1], distance * w[2]), n_);
    }
    if (c0 != 0.0) n_ = multiply(rotation_about(eyes_middle, {0, 1, 0}, c0 * config_.turn_dps * dt), n_);
}

void Navigation::keep_rigid() {
    // Thousands of products a minute would let the rotation drift from orthonormal: Gram–Schmidt each tick.
    Vec3 x{n_[0], n_[1], n_[2]}, y{n_[4], n_[5], n_[6]};
    x = unit(x);
    y = unit(y - dot(y, x) * x);
    const Vec3 z = cross(x, y);
    for (int i = 0; i < 3; ++i) {
        n_[std::size_t(i)] = x[std::size_t(i)];
        n_[4 + std::size_t(i)] = y[std::size_t(i)];
        n_[8 + std::size_t(i)] = z[std::size_t(i)];
    }
    n_[3] = n_[7] = n_[11] = 0.0;
    n_[15] = 1.0;
}

}  // namespace hrr::views
