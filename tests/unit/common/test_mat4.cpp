#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/math/mat4.hpp"
#include "common/math/camera.hpp"

using namespace hrr::math;

TEST(Mat4, MultiplyIsColumnMajor) {
    const Mat4 t = hrr::math::translation(1, 2, 3);
    const Mat4 s{2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1};
    const Mat4 ts = multiply(t, s);  // scale first, then translate
    EXPECT_EQ(at(ts, 0, 0), 2);
    EXPECT_EQ(at(ts, 0, 3), 1);
    EXPECT_EQ(at(ts, 2, 3), 3);
    EXPECT_EQ(multiply(identity(), t), t);
}

TEST(Mat4, DeterminantOfKnownMatrices) {
    EXPECT_DOUBLE_EQ(determinant(identity()), 1.0);
    const Mat4 s{2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 4, 0, 0, 0, 0, 5};
    EXPECT_DOUBLE_EQ(determinant(s), 120.0);
    Mat4 swapped = identity();
    swapped[0] = 0;
    swapped[1] = 1;
    swapped[4] = 1;
    swapped[5] = 0;
    EXPECT_DOUBLE_EQ(determinant(swapped), -1.0);
}

TEST(Mat4, SingularityIsFreeOfUnits) {
    EXPECT_FALSE(is_singular(identity()));
    EXPECT_FALSE(is_singular(hrr::math::perspective(60, 1, 1e-9, 1e9)));  // far/near = 1e18
    EXPECT_FALSE(is_singular(hrr::math::perspective(179.9, 10000, 1e-3, 1e3)));
    EXPECT_FALSE(is_singular(hrr::math::translation(1e12, -1e12, 1e15)));
    Mat4 tiny = identity();
    for (int i : {0, 5, 10}) tiny[static_cast<std::size_t>(i)] = 1e-200;
    EXPECT_FALSE(is_singular(tiny));  // a uniform scale is regular, however small
    EXPECT_TRUE(is_singular(Mat4{}));
    Mat4 flat = identity();
    flat[10] = 0;  // projects onto z = 0
    EXPECT_TRUE(is_singular(flat));
    Mat4 nearly = identity();
    nearly[4] = 1.0;
    nearly[1] = 1.0;
    nearly[5] = 1.0 + 1e-15;  // rows (1, 1) and (1, 1 + 1e-15): equal up to rounding
    EXPECT_TRUE(is_singular(nearly));
    Mat4 nan = identity();
    nan[3] = std::nan("");
    EXPECT_TRUE(is_singular(nan));
}

TEST(Mat4, InverseOfExtremeProjectionsAndPoses) {
    for (const Mat4& m : {hrr::math::perspective(60, 1.5, 1e-3, 1e6), hrr::math::translation(1e9, -3, 7),
                          multiply(hrr::math::perspective(90, 1, 0.1, 100), hrr::math::translation(0, 0, -5))}) {
        const auto inv = inverse(m);
        ASSERT_TRUE(inv);
        const Mat4 id = multiply(m, *inv);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) EXPECT_NEAR(at(id, r, c), r == c ? 1.0 : 0.0, 1e-9);
    }
    EXPECT_FALSE(inverse(Mat4{}));
    const Vec4 p = transform(hrr::math::translation(1, 2, 3), Vec4{1, 1, 1, 1});
    EXPECT_EQ(p, (Vec4{2, 3, 4, 1}));
}
