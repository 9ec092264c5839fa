// A node's frames: complete only with every tile its mark counts, decoded into
// each view's images; UNCHANGED tiles keep the previous frame's pixels; a frame
// cut off and begun again under its number; the frame on the screens is kept; and decoding on a thread of
// its own (DecodeThread), in order, bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "displaynode/store/decode_thread.hpp"
#include "displaynode/store/frame_store.hpp"
#include "protocol/codec/frame_decoder.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using namespace hrr::protocol;
namespace cluster = hrr::protocol::cluster;

namespace {

// A 64×32 view in two 32×32 tiles: colour tiles filled with `value`, depth tiles raw f32 at `depth`.
struct Sender {
    FrameStore& store;
    void views(std::uint64_t number, std::uint64_t keeps_from = 0) {
        store.on_views({number, test::frame_for(number, number, test::simple_view(0, 64, 32), 2, 1), true, keeps_from});
    }
    void colour(std::uint64_t number, std::uint16_t x, std::uint8_t value) {
        Tile t = test::raw_color_tile(number, 0, x, 0, 32, 32);
        std::fill(t.data.begin(), t.data.end(), value);
        store.on_tile({number, std::move(t)});
    }
    void depth(std::uint64_t number, std::uint16_t x, float depth) {
        Tile t = test::raw_color_tile(number, 0, x, 0, 32, 32);
        t.layer = Layer::depth;
        t.codec = Codec::f32;
        for (std::size_t i = 0; i < t.data.size(); i += 4) std::memcpy(&t.data[i], &depth, 4);
        store.on_tile({number, std::move(t)});
    }
    void unchanged(std::uint64_t number, std::uint16_t x) {
        Tile t = test::raw_color_tile(number, 0, x, 0, 32, 32);
        t.tile_flags = tile_flag::unchanged;
        t.raw_size = 0;
        t.data.clear();
        store.on_tile({number, std::move(t)});
    }
    std::optional<std::uint64_t> mark(std::uint64_t number, std::uint32_t tiles, std::string* why = nullptr) {
        return store.on_mark({number, tiles}, why);
    }
    // Views, both colour tiles, mark: a whole frame.
    std::optional<std::uint64_t> whole(std::uint64_t number, std::uint8_t left, std::uint8_t right) {
        views(number);
        colour(number, 0, left);
        colour(number, 32, right);
        return mark(number, 2);
    }
};

}  // namespace

TEST(FrameStore, AFrameWithEveryTileIsDecodedIntoItsViews) {
    ThreadPool pool(2);
    FrameStore store(pool);
    Sender s{store};
    s.views(1);
    s.colour(1, 0, 10);
    s.colour(1, 32, 20);
    s.depth(1, 0, 0.25f);
    s.depth(1, 32, 0.75f);
    ASSERT_EQ(s.mark(1, 4), 1u);
    const auto frame = store.frame(1);
    ASSERT_TRUE(frame);
    const DecodedView* v = frame->view(0);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->color.at(5, 5).r, 10);
    EXPECT_EQ(v->color.at(40, 31).g, 20);
    EXPECT_FLOAT_EQ(v->depth.at(0, 0), 0.25f);
    EXPECT_FLOAT_EQ(v->depth.at(63, 31), 0.75f);
    EXPECT_EQ(store.newest_complete(), 1u);
    EXPECT_EQ(store.counters().complete, 1u);
}

TEST(FrameStore, AFrameMissingATileIsNotComplete) {
    ThreadPool pool(1);
    FrameStore store(pool);
    Sender s{store};
    s.views(1);
    s.colour(1, 0, 10);
    std::string why;
    EXPECT_FALSE(s.mark(1, 2, &why));
    EXPECT_NE(why.find("1 tiles came of 2"), std::string::npos) << why;
    EXPECT_FALSE(store.frame(1));
    EXPECT_EQ(store.counters().discarded, 1u);
    EXPECT_FALSE(s.mark(7, 0)) << "a mark for a frame never begun";
    s.colour(9, 0, 1);  // a tile outside any frame
    EXPECT_EQ(store.counters().refused, 2u);
    EXPECT_EQ(store.counters().frames_lost, 1u) << "the frame short of a tile; a stray mark or tile is no frame lost";
}

TEST(FrameStore, UnchangedTilesKeepThePreviousFramesPixels) {
    ThreadPool pool(2);
    FrameStore store(pool);
    Sender s{store};
    ASSERT_TRUE(s.whole(1, 10, 20));
    s.views(2);
    s.unchanged(2, 0);
    s.colour(2, 32, 30);
    ASSERT_TRUE(s.mark(2, 2));
    const DecodedView* v = store.frame(2)->view(0);
    EXPECT_EQ(v->color.at(0, 0).r, 10) << "unchanged: frame 1's";
    EXPECT_EQ(v->color.at(32, 0).r, 30);
    EXPECT_EQ(store.frame(1)->view(0)->color.at(32, 0).r, 20) << "frame 1 is not changed by frame 2";
}

TEST(FrameStore, UnchangedTilesWithoutTheFrameBeforeAreRefused) {
    ThreadPool pool(1);
    FrameStore store(pool);
    Sender s{store};
    ASSERT_TRUE(s.whole(1, 10, 20));
    s.views(3);  // frame 2 never came whole here
    s.unchanged(3, 0);
    s.colour(3, 32, 30);
    std::string why;
    EXPECT_FALSE(s.mark(3, 2, &why)) << "frame 1's pixels are not frame 2's";
    EXPECT_NE(why.find("without frame 2"), std::string::npos) << why;
    EXPECT_EQ(store.counters().frames_lost, 1u) << "the gateway is told, and sends the next frame whole";
}

TEST(FrameStore, AFrameAfterOnesThatWentToNoNodeKeepsThePixelsOfTheFrameItNames) {
    ThreadPool pool(1);
    FrameStore store(pool);
    Sender s{store};
    ASSERT_TRUE(s.whole(1, 10, 20));
    ASSERT_TRUE(s.whole(2, 11, 21));
    s.views(5, 2);  // frames 3 and 4 went to no node; what they changed comes as content
    s.unchanged(5, 0);
    s.colour(5, 32, 30);
    std::string why;
    ASSERT_TRUE(s.mark(5, 2, &why)) << why;
    EXPECT_EQ(store.frame(5)->view(0)->color.at(0, 0).r, 11) << "unchanged: frame 2's";
    EXPECT_EQ(store.frame(5)->view(0)->color.at(32, 0).r, 30);
    // A frame that names one the node does not have is refused, as one without the frame before it.
    s.views(8, 6);
    s.unchanged(8, 0);
    s.colour(8, 32, 30);
    EXPECT_FALSE(s.mark(8, 2, &why));
    EXPECT_NE(why.find("without frame 6"), std::string::npos) << why;
}

TEST(FrameStore, AFrameOverThePixelBudgetIsRefusedBeforeAnythingIsAllocated) {
    ThreadPool pool(1);
    FrameStore store(pool);
    FrameBegin huge = test::frame_for(1, 1, test::simple_view(0, 16384, 16384), 64, 64);
    for (std::uint16_t v = 1; v < 2; ++v) {
        FrameView extra = huge.views[0];
        extra.spec.view_id = v;
        huge.views.push_back(extra);
    }
    store.on_views({1, huge});  // 2 × 16384² pixels: over the budget
    EXPECT_EQ(store.counters().refused, 1u);
    EXPECT_FALSE(store.on_mark({1, 0}));
    EXPECT_EQ(store.counters().frames_lost, 1u) << "lost once, at its views";
}

TEST(FrameStore, AFrameCutOffBeginsAgainUnderItsNumber) {
    ThreadPool pool(1);
    FrameStore store(pool);
    Sender s{store};
    s.views(1);
    s.colour(1, 0, 10);  // the link goes; the gateway's next frame is number 1 again
    s.views(1);
    s.colour(1, 0, 50);
    s.colour(1, 32, 60);
    ASSERT_EQ(s.mark(1, 2), 1u) << "only the tiles since its views count";
    EXPECT_EQ(store.frame(1)->view(0)->color.at(0, 0).r, 50);
    EXPECT_EQ(store.counters().discarded, 1u);
    EXPECT_EQ(store.counters().frames_lost, 1u);
}

TEST(FrameStore, KeepsTheNewestFramesAndTheOneOnTheScreens) {
    ThreadPool pool(1);
    FrameStore store(pool, 2);
    Sender s{store};
    for (std::uint64_t n = 1; n <= 2; ++n) {
        ASSERT_TRUE(s.whole(n, std::uint8_t(n), std::uint8_t(n)));
    }
    store.pin(1);
    for (std::uint64_t n = 3; n <= 5; ++n) {
        ASSERT_TRUE(s.whole(n, std::uint8_t(n), std::uint8_t(n)));
    }
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{1, 4, 5}));
    EXPECT_EQ(store.frame(1)->view(0)->color.at(0, 0).r, 1);
    constexpr std::uint64_t decoded_view = 64 * 32 * (4 + 4);  // RGBA8 and f32 depth
    EXPECT_EQ(store.held().frames, 3u);
    EXPECT_EQ(store.held().bytes, 3 * decoded_view) << "what /status shows as the node's queue";
    s.views(6);
    s.colour(6, 0, 6);
    EXPECT_EQ(store.held().frames, 4u) << "the frame assembling counts";
    EXPECT_EQ(store.held().bytes, 3 * decoded_view + 32 * 32 * 4) << "with its tiles as they came";
}

// What a slower node may still complete stays, so the nodes still meet on a frame: the frames after the one on
// the screens, up to the store's capacity; what is older than the one on the screens goes at once (the nodes'
// agreement never goes back).
TEST(FrameStore, KeepsTheFramesAfterTheOneOnTheScreensAndNoneBeforeIt) {
    ThreadPool pool(1);
    FrameStore store(pool, 3);
    Sender s{store};
    for (std::uint64_t n = 1; n <= 4; ++n) ASSERT_TRUE(s.whole(n, std::uint8_t(n), std::uint8_t(n)));
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{2, 3, 4})) << "none on the screens yet: the newest";
    store.pin(3);
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{3, 4}));
    for (std::uint64_t n = 5; n <= 7; ++n) ASSERT_TRUE(s.whole(n, std::uint8_t(n), std::uint8_t(n)));
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{3, 5, 6, 7})) << "three after it, the oldest of them gone";
    store.pin(6);
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{6, 7}));
    EXPECT_EQ(store.frame(6)->view(0)->color.at(0, 0).r, 6);
    store.pin(9);  // not a frame it has: nothing changes
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{6, 7}));
    ASSERT_TRUE(s.whole(8, 8, 8));
    ASSERT_TRUE(s.whole(9, 9, 9));
    ASSERT_TRUE(s.whole(10, 10, 10));
    ASSERT_TRUE(s.whole(11, 11, 11));
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{6, 9, 10, 11})) << "6 still on the screens";
}

TEST(FrameStore, ATileThatDoesNotDecodeRefusesItsFrame) {
    ThreadPool pool(1);
    FrameStore store(pool);
    Sender s{store};
    s.views(1);
    Tile outside = test::raw_color_tile(1, 0, 48, 0, 32, 32);  // reaches past the view's 64 columns
    store.on_tile({1, std::move(outside)});
    std::string why;
    EXPECT_FALSE(s.mark(1, 1, &why));
    EXPECT_NE(why.find("outside"), std::string::npos) << why;
    EXPECT_FALSE(store.frame(1));
    EXPECT_EQ(store.counters().frames_lost, 1u);
}

// Decoding on a thread of its own, with one frame at most waiting: a store to assemble frames, and the
// thread, held back where a test needs frames to wait.
class Decoding : public ::testing::Test {
protected:
    // Frame `number` whole (both colour tiles), to the thread.
    void submit_whole(std::uint64_t number, std::uint8_t left, std::uint8_t right) {
        s.views(number);
        s.colour(number, 0, left);
        s.colour(number, 32, right);
        decoder.submit(*store.take_marked({number, 2}));
    }
    // The thread let go, and what it decoded once nothing waits.
    std::vector<DecodeThread::Result> released() {
        decoder.hold(false);
        decoder.wait_until_idle();
        return decoder.take_done();
    }
    ThreadPool pool{1};
    FrameStore store{pool};
    Sender s{store};
    DecodeThread decoder{1, 1};
};

// In order, each frame with the one decoded before it, which has not reached the store.
TEST_F(Decoding, DecodesInOrderEachWithTheFrameBeforeIt) {
    s.views(1);
    s.colour(1, 0, 10);
    s.colour(1, 32, 20);
    auto first = store.take_marked({1, 2});
    ASSERT_TRUE(first);
    decoder.submit(std::move(*first));
    decoder.wait_until_idle();  // decoded, not in the store: one frame waits at most, and frame 2 is not to fold it
    s.views(2);
    s.unchanged(2, 0);
    s.colour(2, 32, 30);
    auto second = store.take_marked({2, 2});
    ASSERT_TRUE(second);
    decoder.submit(std::move(*second));
    decoder.wait_until_idle();
    const auto done = decoder.take_done();
    ASSERT_EQ(done.size(), 2u);
    EXPECT_EQ(done[0].number, 1u);
    ASSERT_TRUE(done[0].frame) << done[0].error;
    ASSERT_TRUE(done[1].frame) << done[1].error;
    EXPECT_EQ(done[1].frame->view(0)->color.at(0, 0).r, 10) << "unchanged: frame 1's, decoded just before";
    EXPECT_EQ(done[1].frame->view(0)->color.at(32, 0).r, 30);
    for (const auto& r : done) store.add_decoded(r.frame);
    EXPECT_EQ(store.complete_numbers(), (std::vector<std::uint64_t>{1, 2}));
    EXPECT_TRUE(decoder.take_done().empty());
}

TEST_F(Decoding, AFrameThatDoesNotDecodeIsReportedAndTheOneNeedingItFailsToo) {
    s.views(1);
    store.on_tile({1, test::raw_color_tile(1, 0, 48, 0, 32, 32)});  // past the view's 64 columns
    decoder.submit(*store.take_marked({1, 1}));
    decoder.wait_until_idle();
    s.views(2);
    s.unchanged(2, 0);
    s.colour(2, 32, 30);
    decoder.submit(*store.take_marked({2, 2}));
    decoder.wait_until_idle();
    const auto done = decoder.take_done();
    ASSERT_EQ(done.size(), 2u);
    EXPECT_FALSE(done[0].frame);
    EXPECT_NE(done[0].error.find("outside"), std::string::npos) << done[0].error;
    EXPECT_FALSE(done[1].frame);
    EXPECT_NE(done[1].error.find("without frame 1"), std::string::npos) << done[1].error;
    store.count_lost(2);
    EXPECT_EQ(store.counters().frames_lost, 2u);
}

// Frames beyond the waiting one are folded into the frame after them, held back from decoding so that they
// wait: the later frame takes the dropped one's tiles where it keeps them, and nothing is refused.
TEST_F(Decoding, AFrameDroppedFromTheWaitingOnesIsFoldedIntoTheNext) {
    ASSERT_TRUE(s.whole(1, 10, 20));  // decoded here; the decoder starts with frame 2
    decoder.hold(true);
    s.views(2);
    s.colour(2, 0, 30);
    s.unchanged(2, 32);
    decoder.submit(*store.take_marked({2, 2}));
    s.views(3);
    s.unchanged(3, 0);
    s.colour(3, 32, 40);
    decoder.submit(*store.take_marked({3, 2}));  // frame 2 goes, into frame 3: its left tile, 30
    s.views(4);
    s.unchanged(4, 0);  // as in frame 3: 30, from frame 2
    decoder.submit(*store.take_marked({4, 1}));  // frame 3 goes, into frame 4; the right is frame 3's 40
    const auto dropped = decoder.take_dropped();
    EXPECT_EQ(dropped.folded, 2u);
    EXPECT_EQ(dropped.lost, 0u);
    const auto done = released();
    ASSERT_EQ(done.size(), 1u);
    EXPECT_EQ(done[0].number, 4u);
    ASSERT_TRUE(done[0].frame) << done[0].error;
    EXPECT_EQ(done[0].frame->view(0)->color.at(0, 0).r, 30);
    EXPECT_EQ(done[0].frame->view(0)->color.at(32, 0).r, 40);
}

TEST_F(Decoding, AFoldedFrameKeepsWhatTheDroppedOneKeptFromItsPredecessor) {
    submit_whole(1, 10, 20);
    decoder.wait_until_idle();  // frame 1 decoded: the decoder's predecessor
    decoder.hold(true);
    s.views(2);
    s.colour(2, 0, 50);  // only its left tile came (the right not routed to this node): its right is frame 1's
    decoder.submit(*store.take_marked({2, 1}));
    s.views(3);
    s.unchanged(3, 0);
    s.unchanged(3, 32);
    decoder.submit(*store.take_marked({3, 2}));
    const auto done = released();
    ASSERT_EQ(done.size(), 2u);
    ASSERT_TRUE(done[1].frame) << done[1].error;
    EXPECT_EQ(done[1].number, 3u);
    EXPECT_EQ(done[1].frame->view(0)->color.at(0, 0).r, 50) << "frame 2's, folded in";
    EXPECT_EQ(done[1].frame->view(0)->color.at(32, 0).r, 20) << "frame 1's, which frame 2 kept";
}

TEST_F(Decoding, AFrameOfOtherViewsCannotBeFoldedAndIsLost) {
    decoder.hold(true);
    submit_whole(1, 10, 20);
    store.on_views({2, test::frame_for(2, 2, test::simple_view(0, 32, 32), 1, 1)});  // another size
    decoder.submit(*store.take_marked({2, 0}));
    const auto dropped = decoder.take_dropped();
    EXPECT_EQ(dropped.lost, 1u);
    EXPECT_EQ(dropped.folded, 0u);
    const auto done = released();
    ASSERT_EQ(done.size(), 1u);
    EXPECT_TRUE(done[0].frame) << "frame 2 needs nothing of frame 1";
}

TEST_F(Decoding, HeldBackManyFramesOnlyTheNewestIsDecoded) {
    decoder.hold(true);
    constexpr std::uint64_t frames = 8;
    for (std::uint64_t f = 1; f <= frames; ++f) {
        s.views(f);
        s.colour(f, 0, std::uint8_t(f));
        if (f == 1) s.colour(f, 32, 99);
        else s.unchanged(f, 32);  // frame 1's, through every fold
        decoder.submit(*store.take_marked({f, 2}));
    }
    EXPECT_EQ(decoder.take_dropped().folded, frames - 1);
    const FrameStoreHeld waiting = decoder.held();
    EXPECT_EQ(waiting.frames, 1u) << "one frame waits: every other was folded into it";
    EXPECT_EQ(waiting.bytes, 2u * 32 * 32 * 4) << "its two colour tiles as they came (frame 1's right among them)";
    const auto done = released();
    ASSERT_EQ(done.size(), 1u);
    ASSERT_TRUE(done[0].frame) << done[0].error;
    EXPECT_EQ(done[0].number, frames);
    EXPECT_EQ(done[0].frame->view(0)->color.at(0, 0).r, frames);
    EXPECT_EQ(done[0].frame->view(0)->color.at(32, 0).r, 99);
}

// Folding needs the frame right before: frame 6 was lost here, so frame 7's UNCHANGED tiles keep pixels
// that frame 5 does not have; and the views' base (size, depth convention, background) must be the same.
TEST_F(Decoding, NoFoldAcrossALostFrameOrOtherBackgrounds) {
    decoder.hold(true);
    submit_whole(5, 10, 20);
    s.views(6);
    s.colour(6, 0, 30);
    EXPECT_FALSE(store.take_marked({6, 2})) << "short of a tile";
    s.views(7);
    s.unchanged(7, 0);
    s.colour(7, 32, 40);
    decoder.submit(*store.take_marked({7, 2}));
    auto dropped = decoder.take_dropped();
    EXPECT_EQ(dropped.folded, 0u);
    EXPECT_EQ(dropped.lost, 1u);
    auto done = released();
    ASSERT_EQ(done.size(), 1u);
    EXPECT_FALSE(done[0].frame) << "frame 7 without frame 6 is refused, not shown with frame 5's pixels";
    EXPECT_NE(done[0].error.find("without frame 6"), std::string::npos) << done[0].error;

    decoder.hold(true);
    submit_whole(8, 10, 20);
    FrameBegin other = test::frame_for(9, 9, test::simple_view(0, 64, 32), 2, 1);
    other.views[0].background = {0.5f, 0.5f, 0.5f, 1.0f};
    store.on_views({9, other});
    s.colour(9, 0, 50);
    s.colour(9, 32, 60);
    decoder.submit(*store.take_marked({9, 2}));
    dropped = decoder.take_dropped();
    EXPECT_EQ(dropped.lost, 1u) << "another background: frame 8 cannot fold into 9";
    done = released();
    ASSERT_EQ(done.size(), 1u);
    EXPECT_TRUE(done[0].frame) << done[0].error;
}

// Several views and both layers, BACKGROUND and UNCHANGED on both sides of a fold.
TEST_F(Decoding, AFoldKeepsLayersAndViewsApart) {
    auto begin_of = [](std::uint64_t n) {
        FrameBegin b = test::frame_for(n, n, test::simple_view(0, 32, 32), 1, 1);
        FrameView second = b.views[0];
        second.spec.view_id = 1;
        b.views.push_back(second);
        return b;
    };
    auto colour = [&](std::uint64_t n, std::uint16_t view, std::uint8_t value) {
        Tile t = test::raw_color_tile(n, view, 0, 0, 32, 32);
        std::fill(t.data.begin(), t.data.end(), value);
        store.on_tile({n, std::move(t)});
    };
    auto depth = [&](std::uint64_t n, std::uint16_t view, float value) {
        Tile t = test::raw_color_tile(n, view, 0, 0, 32, 32);
        t.layer = Layer::depth;
        t.codec = Codec::f32;
        for (std::size_t i = 0; i < t.data.size(); i += 4) std::memcpy(&t.data[i], &value, 4);
        store.on_tile({n, std::move(t)});
    };
    auto flagged = [&](std::uint64_t n, std::uint16_t view, Layer layer, std::uint8_t flag) {
        Tile t = test::raw_color_tile(n, view, 0, 0, 32, 32);
        t.layer = layer;
        t.tile_flags = flag;
        t.raw_size = 0;
        t.data.clear();
        store.on_tile({n, std::move(t)});
    };
    store.on_views({1, begin_of(1)});
    colour(1, 0, 10);
    depth(1, 0, 0.25f);
    colour(1, 1, 11);
    depth(1, 1, 0.75f);
    decoder.submit(*store.take_marked({1, 4}));
    decoder.wait_until_idle();
    decoder.hold(true);
    store.on_views({2, begin_of(2)});
    colour(2, 0, 20);                                       // view 0 colour changes
    flagged(2, 0, Layer::depth, tile_flag::unchanged);      // its depth stays 0.25
    flagged(2, 1, Layer::color, tile_flag::background);     // view 1 colour: background
    depth(2, 1, 0.5f);                                      // view 1 depth changes
    decoder.submit(*store.take_marked({2, 4}));
    store.on_views({3, begin_of(3)});
    flagged(3, 0, Layer::color, tile_flag::unchanged);      // 20, from frame 2
    flagged(3, 0, Layer::depth, tile_flag::unchanged);      // 0.25, through frame 2 from frame 1
    flagged(3, 1, Layer::color, tile_flag::unchanged);      // background, from frame 2
    flagged(3, 1, Layer::depth, tile_flag::unchanged);      // 0.5, from frame 2
    decoder.submit(*store.take_marked({3, 4}));
    EXPECT_EQ(decoder.take_dropped().folded, 1u);
    const auto done = released();
    ASSERT_EQ(done.size(), 2u);
    const auto& f = done[1].frame;
    ASSERT_TRUE(f) << done[1].error;
    EXPECT_EQ(f->view(0)->color.at(0, 0).r, 20);
    EXPECT_EQ(f->view(0)->depth.at(0, 0), 0.25f);
    EXPECT_EQ(f->view(1)->color.at(0, 0), codec::to_rgba8(begin_of(3).views[1].background));
    EXPECT_EQ(f->view(1)->depth.at(0, 0), 0.5f);
}
