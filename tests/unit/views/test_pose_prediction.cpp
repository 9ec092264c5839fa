// tracking.predict_ms's extrapolation (views/pose_prediction.hpp): a head moving or turning at a steady
// rate is predicted exactly; too few samples, samples older than the window or a pose far ahead of the
// newest sample give no prediction or a bounded one.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "views/pose_prediction.hpp"

using namespace hrr;
using namespace std::chrono_literals;
using views::PosePredictor;

namespace {
const PosePredictor::Clock::time_point t0 = PosePredictor::Clock::time_point{} + 1h;
}

TEST(PosePrediction, ASteadyWalkAndTurnArePredictedExactly) {
    PosePredictor p;
    EXPECT_FALSE(p.at(t0));
    // 0.5 m/s along x, turning 90°/s about +y, a sample every 10 ms.
    const auto pose_at = [](double s) {
        return math::multiply(math::translation(0.5 * s, 1.7, 0), math::rotation_about({0, 0, 0}, {0, 1, 0}, 90 * s));
    };
    p.add(t0, pose_at(0));
    EXPECT_FALSE(p.at(t0 + 20ms)) << "one sample: no line";
    for (int i = 1; i <= 5; ++i) p.add(t0 + i * 10ms, pose_at(0.01 * i));
    const auto ahead = p.at(t0 + 50ms + 30ms);
    ASSERT_TRUE(ahead);
    const math::Mat4 expected = pose_at(0.08);
    for (std::size_t i = 0; i < 16; ++i) EXPECT_NEAR((*ahead)[i], expected[i], 1e-9) << i;
}

TEST(PosePrediction, ATurnAboutTheHeadsOwnAxisIsPredictedOnTheRightSide) {
    // Tilted 90° about x, then turning about its own y at 60°/s: R0 · Ry(ωt), not Ry(ωt) · R0.
    const math::Mat4 tilted = math::rotation_about({0, 0, 0}, {1, 0, 0}, 90);
    const auto pose_at = [&](double s) { return math::multiply(tilted, math::rotation_about({0, 0, 0}, {0, 1, 0}, 60 * s)); };
    PosePredictor p;
    for (int i = 0; i <= 4; ++i) p.add(t0 + i * 10ms, pose_at(0.01 * i));
    const auto ahead = p.at(t0 + 40ms + 40ms);
    ASSERT_TRUE(ahead);
    const math::Mat4 expected = pose_at(0.08);
    for (std::size_t i = 0; i < 16; ++i) EXPECT_NEAR((*ahead)[i], expected[i], 1e-9) << i;
    // Nearly half a turn between samples: no fit, the caller keeps the pose as it was.
    PosePredictor spin;
    spin.add(t0, math::identity());
    spin.add(t0 + 10ms, math::rotation_about({0, 0, 0}, {0, 1, 0}, 175));
    EXPECT_FALSE(spin.at(t0 + 20ms));
}

TEST(PosePrediction, OldSamplesAndFarHorizonsAreBounded) {
    PosePredictor p;
    const auto at_x = [](double x) { return math::translation(x, 1.7, 0); };
    p.add(t0, at_x(0));
    p.add(t0 + 10ms, at_x(0.01));  // 1 m/s
    EXPECT_NEAR((*p.at(t0 + 10ms + 20ms))[12], 0.03, 1e-12);
    EXPECT_NEAR((*p.at(t0 + 10ms + 1s))[12], 0.01 + PosePredictor::max_ahead.count() / 1000.0, 1e-12) << "no more than max_ahead past the newest";
    p.add(t0 + 200ms, at_x(0.5));  // after a pause: the older samples are out of the window
    EXPECT_FALSE(p.at(t0 + 220ms)) << "one sample in the window";
    p.add(t0 + 190ms, at_x(9));  // out of order: ignored
    p.add(t0 + 210ms, at_x(0.5));
    EXPECT_NEAR((*p.at(t0 + 230ms))[12], 0.5, 1e-12) << "standing still";
}
