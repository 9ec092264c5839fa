// Back-pressure decisions, fed queue sizes: when to start rendering, when to drop a frame whole.
#include <gtest/gtest.h>

#include "remote/server/send_pacing.hpp"

using hrr::remote::SendPacing;

TEST(SendPacing, BeforeTheFirstFrameTheFloorIsAFrame) {
    const SendPacing p(1000);
    EXPECT_TRUE(p.room_to_render(1000));
    EXPECT_FALSE(p.room_to_render(1001));
    EXPECT_FALSE(p.must_drop(2000));
    EXPECT_TRUE(p.must_drop(2001));
}

TEST(SendPacing, AFrameIsTheSizeOfTheLastOneSent) {
    SendPacing p(1000);
    p.frame_sent(50'000);
    EXPECT_TRUE(p.room_to_render(50'000)) << "one frame may wait while the next renders";
    EXPECT_FALSE(p.room_to_render(50'001));
    EXPECT_FALSE(p.must_drop(100'000));
    EXPECT_TRUE(p.must_drop(100'001)) << "more than two frames waiting: drop the one just rendered";
    p.frame_sent(10);  // a nearly empty frame does not make the bound tiny
    EXPECT_EQ(p.frame_estimate(), 1000u);
}
