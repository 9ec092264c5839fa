// Frames numbered by the gateway across reconnects; frames the link cut off
// are counted and never completed.
#include <gtest/gtest.h>

#include "gateway/frame_assembler.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::gateway;
using namespace hrr::protocol;
using namespace hrr::test;

TEST(FrameAssembler, FramesAreNumberedFromOneAndCompleteWithTheirTiles) {
    FrameAssembler a;
    EXPECT_EQ(a.begin(frame_for(10, 1, simple_view(0, 64, 32), 2, 1)), 1u);
    EXPECT_EQ(a.tile(raw_color_tile(10, 0, 0, 0, 32, 32)), 1u);
    Tile flagged = raw_color_tile(10, 0, 32, 0, 32, 32);
    flagged.tile_flags = tile_flag::background;
    EXPECT_EQ(a.tile(flagged), 1u);
    const auto done = a.end(FrameEnd{10, 2, 1, 0, 1});
    ASSERT_TRUE(done);
    EXPECT_EQ(done->number, 1u);
    EXPECT_EQ(done->request_id, 1u);
    EXPECT_EQ(done->tiles, 2u);
    EXPECT_EQ(a.counters().tiles_flagged, 1u);
    EXPECT_FALSE(a.tile(raw_color_tile(10, 0, 0, 0, 32, 32))) << "no frame is open";
}

TEST(FrameAssembler, AFrameCutOffByTheLinkIsCountedAndLeavesNoGapInTheNumbers) {
    FrameAssembler a;
    ASSERT_EQ(a.begin(frame_for(4, 1, simple_view(0, 64, 32), 2, 1)), 1u);
    ASSERT_TRUE(a.end(FrameEnd{4, 0, 0, 0, 0}));
    EXPECT_EQ(a.begin(frame_for(5, 2, simple_view(0, 64, 32), 2, 1)), 2u);
    a.tile(raw_color_tile(5, 0, 0, 0, 32, 32));
    EXPECT_EQ(a.link_lost(), 2u) << "frame 2 was open";
    EXPECT_FALSE(a.end(FrameEnd{5, 2, 0, 0, 0})) << "a frame cut off never completes";
    EXPECT_EQ(a.last_number(), 1u) << "numbers count complete frames";
    // The remote starts its frame ids again after a reconnect; ours go on, from the last complete one.
    EXPECT_EQ(a.begin(frame_for(1, 1, simple_view(0, 64, 32), 2, 1)), 2u);
    ASSERT_TRUE(a.end(FrameEnd{1, 0, 0, 0, 0}));
    EXPECT_EQ(a.last_number(), 2u);
    EXPECT_EQ(a.counters().received, 3u);
    EXPECT_EQ(a.counters().complete, 2u);
    EXPECT_EQ(a.counters().cut_off, 1u);
    EXPECT_FALSE(a.link_lost()) << "nothing open";
}
