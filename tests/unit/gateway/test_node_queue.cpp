// A node's queue drops whole frames, oldest unsent first, never one already
// partly sent, and never a single tile.
#include <gtest/gtest.h>

#include "gateway/node_queue.hpp"

using hrr::gateway::ClusterSend;
using hrr::gateway::NodeQueue;
using hrr::gateway::Outgoing;

namespace {
Outgoing message(std::uint8_t frame, std::uint8_t index) {
    return std::make_shared<const ClusterSend>(ClusterSend{{frame, index, 0, 0}, nullptr, {}, false});
}

void add_frame(NodeQueue& q, std::uint8_t frame, int messages) {
    q.begin_frame(frame);
    for (int i = 0; i < messages; ++i) q.push(message(frame, std::uint8_t(i)));
    q.end_frame();
}

std::vector<std::uint8_t> frames_popped(NodeQueue& q) {
    std::vector<std::uint8_t> frames;
    while (auto m = q.pop())
        if (frames.empty() || frames.back() != (*m)->encoded[0]) frames.push_back((*m)->encoded[0]);
    return frames;
}
}  // namespace

TEST(NodeQueue, MessagesLeaveInOrderFrameByFrame) {
    NodeQueue q(3);
    add_frame(q, 1, 3);
    add_frame(q, 2, 2);
    EXPECT_EQ(q.bytes_waiting(), 5u * 4);
    std::vector<std::pair<int, int>> order;
    while (auto m = q.pop()) order.emplace_back((*m)->encoded[0], (*m)->encoded[1]);
    EXPECT_EQ(order, (std::vector<std::pair<int, int>>{{1, 0}, {1, 1}, {1, 2}, {2, 0}, {2, 1}}));
    EXPECT_EQ(q.bytes_waiting(), 0u);
    EXPECT_EQ(q.frames_dropped(), 0u);
}

TEST(NodeQueue, AStalledNodeLosesItsOldestWholeFrames) {
    NodeQueue q(2);
    for (std::uint8_t f = 1; f <= 5; ++f) add_frame(q, f, 4);
    EXPECT_EQ(q.frames_dropped(), 3u);
    EXPECT_EQ(frames_popped(q), (std::vector<std::uint8_t>{4, 5}));
}

TEST(NodeQueue, AFramePartlySentIsNeverDropped) {
    NodeQueue q(1);
    add_frame(q, 1, 3);
    ASSERT_TRUE(q.pop());  // frame 1 is on its way
    add_frame(q, 2, 3);    // one unsent frame fits
    add_frame(q, 3, 3);    // frame 2 goes, frame 1 stays
    EXPECT_EQ(q.frames_dropped(), 1u);
    EXPECT_EQ(frames_popped(q), (std::vector<std::uint8_t>{1, 3}));
}

TEST(NodeQueue, AFrameCutOffByTheLinkLeavesOnlyWhatAlreadyWent) {
    NodeQueue q(3);
    q.begin_frame(1);
    q.push(message(1, 0));
    q.push(message(1, 1));
    ASSERT_TRUE(q.pop());  // its first message went
    q.abandon_frame();
    EXPECT_FALSE(q.pop()) << "the rest of frame 1 never goes";
    add_frame(q, 2, 1);
    EXPECT_EQ(frames_popped(q), (std::vector<std::uint8_t>{2}));
    q.begin_frame(3);
    q.push(message(3, 0));
    q.begin_frame(4);  // frame 3 never ended: abandoned, unsent, gone
    q.push(message(4, 0));
    q.end_frame();
    EXPECT_EQ(frames_popped(q), (std::vector<std::uint8_t>{4}));
    EXPECT_EQ(q.bytes_waiting(), 0u);
}

TEST(NodeQueue, AFrameStillBeingFilledWaits) {
    NodeQueue q(2);
    q.begin_frame(1);
    q.push(message(1, 0));
    ASSERT_TRUE(q.pop());
    EXPECT_FALSE(q.pop()) << "nothing more yet, but the frame is not over";
    q.push(message(1, 1));
    EXPECT_TRUE(q.pop());
}

// A frame that holds an UNCHANGED tile needs the frame before it on the node: it goes with that one.
TEST(NodeQueue, AFrameThatNeedsADroppedOneIsDroppedWithIt) {
    NodeQueue q(2);
    const auto unchanged_tile = [](std::uint8_t frame) {
        hrr::protocol::Tile t;
        t.tile_flags = hrr::protocol::tile_flag::unchanged;
        return std::make_shared<const ClusterSend>(ClusterSend{{frame, 9, 0, 0}, std::make_shared<const hrr::protocol::Tile>(t), {}, false});
    };
    add_frame(q, 1, 2);
    q.begin_frame(2);  // frame 2 keeps some of frame 1's tiles
    q.push(message(2, 0));
    q.push(unchanged_tile(2));
    q.end_frame();
    EXPECT_EQ(q.begin_frame(3), 2u) << "frame 1 made room, and frame 2 is of no use without it";
    q.push(message(3, 0));
    q.end_frame();
    EXPECT_EQ(q.frames_dropped(), 2u);
    EXPECT_EQ(frames_popped(q), (std::vector<std::uint8_t>{3}));
    EXPECT_EQ(q.bytes_waiting(), 0u);
    // A frame whose tiles are whole in themselves stays when the one before it goes.
    add_frame(q, 4, 1);
    add_frame(q, 5, 1);
    EXPECT_EQ(q.begin_frame(6), 1u);
    q.push(message(6, 0));
    q.end_frame();
    EXPECT_EQ(frames_popped(q), (std::vector<std::uint8_t>{5, 6}));
}
