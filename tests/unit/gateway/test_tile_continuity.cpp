// An UNCHANGED tile goes to a node as that flag only when the node holds the
// tile from its frame before; otherwise as the content last received for it.
#include <gtest/gtest.h>

#include "gateway/tile_continuity.hpp"

using namespace hrr;
using namespace hrr::protocol;
using hrr::gateway::TileContinuity;

namespace {
using TilePtr = std::shared_ptr<const Tile>;

TilePtr tile_at(int x, std::uint8_t flags, std::uint8_t fill, std::uint16_t view = 0, Layer layer = Layer::color) {
    Tile t;
    t.view_id = view;
    t.layer = layer;
    t.x = std::uint16_t(x);
    t.w = t.h = 64;
    t.tile_flags = flags;
    if (flags == 0) t.data.assign(16, fill);
    return std::make_shared<const Tile>(std::move(t));
}

std::vector<FrameView> views(std::uint16_t width = 256, DepthConvention convention = DepthConvention::reversed) {
    FrameView v;
    v.spec.view_id = 0;
    v.spec.width = width;
    v.spec.height = 64;
    v.spec.depth_convention = convention;
    v.tiles_x = std::uint16_t(width / 64);
    v.tiles_y = 1;
    return {v};
}

// One frame of tiles, each to the given ranks; what each rank was given, in order.
std::map<int, std::vector<TilePtr>> frame(TileContinuity& c, const std::vector<std::pair<TilePtr, std::vector<int>>>& tiles,
                                          const std::vector<FrameView>& frame_views = views()) {
    std::map<int, std::vector<TilePtr>> given;
    c.frame_begins(frame_views);
    for (const auto& [tile, ranks] : tiles) {
        c.remember(tile);
        for (int rank : ranks) given[rank].push_back(c.for_node(rank, tile));
    }
    c.frame_ends();
    return given;
}

constexpr std::uint8_t unchanged = tile_flag::unchanged;
constexpr std::uint8_t background = tile_flag::background;
}  // namespace

TEST(TileContinuity, ANodeThatHoldsTheTileGetsTheFlag) {
    TileContinuity c;
    const auto content = tile_at(0, 0, 7);
    frame(c, {{content, {1}}});
    const auto flag = tile_at(0, unchanged, 0);
    const auto given = frame(c, {{flag, {1}}});
    EXPECT_EQ(given.at(1)[0], flag);
    // And again: a flag it was given counts as held, frame after frame.
    const auto again = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{again, {1}}}).at(1)[0], again);
}

TEST(TileContinuity, ANodeNewlyRoutedTheTileGetsItsLastContent) {
    TileContinuity c;
    const auto content = tile_at(0, 0, 7);
    frame(c, {{content, {1}}});  // node 2 is not routed it (a cube face it cannot see yet)
    const auto flag = tile_at(0, unchanged, 0);
    const auto given = frame(c, {{flag, {1, 2}}});
    EXPECT_EQ(given.at(1)[0], flag);
    EXPECT_EQ(given.at(2)[0], content) << "node 2's frame before has older pixels there";
    // From now on node 2 holds it.
    const auto next = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{next, {1, 2}}}).at(2)[0], next);
}

TEST(TileContinuity, ANodeNotRoutedATileForAFrameNoLongerHoldsIt) {
    TileContinuity c;
    const auto first = tile_at(0, 0, 7);
    frame(c, {{first, {1, 2}}});
    const auto changed = tile_at(0, 0, 9);
    frame(c, {{changed, {1}}});  // the head turned: node 2 not routed it, and missed the change
    const auto flag = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{flag, {1, 2}}}).at(2)[0], changed) << "the newest content, not the one node 2 saw";
}

TEST(TileContinuity, ANodeThatLostTheFrameBeforeGetsEveryUnchangedTileAsContent) {
    TileContinuity c;
    const auto a = tile_at(0, 0, 1), b = tile_at(64, 0, 2);
    frame(c, {{a, {1, 2}}, {b, {1, 2}}});
    c.node_lost_frame(2);  // its queue dropped that frame
    const auto fa = tile_at(0, unchanged, 0), fb = tile_at(64, unchanged, 0), changed = tile_at(128, 0, 3);
    const auto given = frame(c, {{fa, {1, 2}}, {fb, {1, 2}}, {changed, {1, 2}}});
    EXPECT_EQ(given.at(1), (std::vector<TilePtr>{fa, fb, changed}));
    EXPECT_EQ(given.at(2), (std::vector<TilePtr>{a, b, changed}));
}

TEST(TileContinuity, AFrameThatWentToNoNodeTakesFromTheNodesOnlyWhatItChanged) {
    TileContinuity c;
    const auto a = tile_at(0, 0, 1), b = tile_at(64, 0, 2), d = tile_at(128, 0, 4);
    frame(c, {{a, {1, 2}}, {b, {1, 2}}, {d, {1}}});
    // Refused: it changes b and brings background at d, keeps a.
    const auto b2 = tile_at(64, 0, 3), d2 = tile_at(128, background, 0);
    c.frame_begins(views());
    c.frame_refused();
    for (const auto& t : {tile_at(0, unchanged, 0), b2, d2}) c.remember(t);
    c.frame_ends();
    // The next frame keeps the last one sent: a as the flag, b and d as what the refused frame made them.
    const auto fa = tile_at(0, unchanged, 0), fb = tile_at(64, unchanged, 0), fd = tile_at(128, unchanged, 0);
    const auto given = frame(c, {{fa, {1, 2}}, {fb, {1, 2}}, {fd, {1, 2}}});
    EXPECT_EQ(given.at(1), (std::vector<TilePtr>{fa, b2, d2}));
    EXPECT_EQ(given.at(2), (std::vector<TilePtr>{fa, b2, d2}));
    // And what they were given is what they hold: the frame after keeps it all.
    const auto ga = tile_at(0, unchanged, 0), gb = tile_at(64, unchanged, 0), gd = tile_at(128, unchanged, 0);
    EXPECT_EQ(frame(c, {{ga, {1}}, {gb, {1}}, {gd, {1}}}).at(1), (std::vector<TilePtr>{ga, gb, gd}));
}

TEST(TileContinuity, FramesInARowThatWentToNoNodeAddUpWhatTheyChanged) {
    TileContinuity c;
    const auto a = tile_at(0, 0, 1), b = tile_at(64, 0, 2), d = tile_at(128, 0, 4);
    frame(c, {{a, {1}}, {b, {1}}, {d, {1}}});
    const auto refused = [&](const std::vector<TilePtr>& tiles) {
        c.frame_begins(views());
        c.frame_refused();
        for (const auto& t : tiles) c.remember(t);
        c.frame_ends();
    };
    const auto a2 = tile_at(0, 0, 5), b2 = tile_at(64, 0, 6);
    refused({a2, tile_at(64, unchanged, 0), tile_at(128, unchanged, 0)});
    refused({tile_at(0, unchanged, 0), b2, tile_at(128, unchanged, 0)});
    const auto fa = tile_at(0, unchanged, 0), fb = tile_at(64, unchanged, 0), fd = tile_at(128, unchanged, 0);
    EXPECT_EQ(frame(c, {{fa, {1}}, {fb, {1}}, {fd, {1}}}).at(1), (std::vector<TilePtr>{a2, b2, fd}));
}

TEST(TileContinuity, BackgroundIsContentAndTheLayersAndViewsAreApart) {
    TileContinuity c;
    const auto bg = tile_at(0, background, 0);
    const auto depth = tile_at(0, 0, 5, 0, Layer::depth);
    const auto other_view = tile_at(0, 0, 6, 1);
    auto two_views = views();
    two_views.push_back(two_views[0]);
    two_views[1].spec.view_id = 1;
    frame(c, {{bg, {1}}, {depth, {1}}, {other_view, {1}}}, two_views);
    const auto flag_colour = tile_at(0, unchanged, 0), flag_depth = tile_at(0, unchanged, 0, 0, Layer::depth),
               flag_view = tile_at(0, unchanged, 0, 1);
    const auto given = frame(c, {{flag_colour, {2}}, {flag_depth, {2}}, {flag_view, {2}}}, two_views);
    EXPECT_EQ(given.at(2), (std::vector<TilePtr>{bg, depth, other_view}));
    EXPECT_EQ(c.positions_kept(), 3u);
}

TEST(TileContinuity, WithNothingKeptTheFlagGoesAsItCame) {
    TileContinuity c;
    const auto flag = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{flag, {1}}}).at(1)[0], flag) << "the node judges it: it refuses the frame rather than show a guess";
}

TEST(TileContinuity, AFrameCutOffForgetsEverything) {
    TileContinuity c;
    frame(c, {{tile_at(0, 0, 1), {1}}});
    c.frame_begins(views());
    c.remember(tile_at(0, 0, 2));  // a tile of the frame the link then cut off: the nodes never got it
    c.forget();
    EXPECT_EQ(c.positions_kept(), 0u);
    const auto flag = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{flag, {1}}}).at(1)[0], flag);
}

TEST(TileContinuity, AResizedViewAnotherTileGridOrDepthConventionStartsAfresh) {
    auto regridded = views();
    regridded[0].tiles_x = 8;
    for (const auto& changed : {views(320), views(256, DepthConvention::standard), regridded}) {
        TileContinuity c;
        frame(c, {{tile_at(0, 0, 7), {1}}, {tile_at(0, 0, 8, 1), {1}}});
        auto with_view_1 = changed;
        with_view_1.push_back(views()[0]);
        with_view_1.back().spec.view_id = 1;
        c.frame_begins(with_view_1);
        EXPECT_EQ(c.positions_kept(), 1u) << "view 0's content is of no more use; view 1's is kept";
        const auto flag = tile_at(0, unchanged, 0), flag_1 = tile_at(0, unchanged, 0, 1);
        c.remember(flag);
        c.remember(flag_1);
        EXPECT_EQ(c.for_node(1, flag), flag) << "nothing kept to give: the node judges it (its FrameStore started view 0 afresh)";
        EXPECT_EQ(c.for_node(1, flag_1), flag_1) << "view 1 unchanged: node 1 still holds it";
        c.frame_ends();
    }
}

TEST(TileContinuity, ANodeLostInTheMiddleOfAFrameGetsTheNextOneWholeToo) {
    TileContinuity c;
    const auto a = tile_at(0, 0, 1), b = tile_at(64, 0, 2);
    frame(c, {{a, {1}}, {b, {1}}});
    c.frame_begins(views());
    const auto fa = tile_at(0, unchanged, 0), fb = tile_at(64, unchanged, 0);
    c.remember(fa);
    EXPECT_EQ(c.for_node(1, fa), fa);  // it held a then
    c.node_lost_frame(1);              // its report comes: it never completed the frame before
    c.remember(fb);
    EXPECT_EQ(c.for_node(1, fb), b) << "the rest of this frame whole";
    c.frame_ends();
    // This frame had a flag that needed the lost one: the node refuses it, so the next comes whole as well.
    const auto fa2 = tile_at(0, unchanged, 0), fb2 = tile_at(64, unchanged, 0);
    EXPECT_EQ(frame(c, {{fa2, {1}}, {fb2, {1}}}).at(1), (std::vector<TilePtr>{a, b}));
    // Told between frames instead, the frame after is whole and is then held.
    c.node_lost_frame(1);
    frame(c, {{tile_at(0, unchanged, 0), {1}}});
    const auto fa3 = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{fa3, {1}}}).at(1)[0], fa3);
}

TEST(TileContinuity, ContentOfAnotherTileSizeIsNotGiven) {
    TileContinuity c;
    frame(c, {{tile_at(0, 0, 7), {1}}});
    Tile smaller = *tile_at(0, unchanged, 0);
    smaller.w = smaller.h = 32;
    const auto flag = std::make_shared<const Tile>(smaller);
    EXPECT_EQ(frame(c, {{flag, {2}}}).at(2)[0], flag);
}

TEST(TileContinuity, AViewThatComesBackGetsTheContentKeptOfIt) {
    TileContinuity c;
    const auto a = tile_at(0, 0, 1);
    frame(c, {{a, {1}}});
    auto other_view = views();
    other_view[0].spec.view_id = 4;
    frame(c, {{tile_at(0, 0, 3, 4), {1}}}, other_view);  // view 0 is not in this frame: its screen behind the eye
    EXPECT_EQ(c.positions_kept(), 2u) << "view 0's content is kept while it is away";
    const auto flag = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{flag, {1}}}).at(1)[0], a) << "the node's frame before has no view 0: it gets the content";
}

TEST(TileContinuity, AViewAwayFromAFrameThatWentToNoNodeKeepsWhatAnEarlierOneChanged) {
    TileContinuity c;
    frame(c, {{tile_at(0, 0, 1), {1}}});
    const auto refused = [&](const std::vector<TilePtr>& tiles, const std::vector<FrameView>& frame_views) {
        c.frame_begins(frame_views);
        c.frame_refused();
        for (const auto& t : tiles) c.remember(t);
        c.frame_ends();
    };
    const auto changed = tile_at(0, 0, 2);
    refused({changed}, views());
    auto other_view = views();
    other_view[0].spec.view_id = 4;
    refused({tile_at(0, 0, 3, 4)}, other_view);
    const auto flag = tile_at(0, unchanged, 0);
    EXPECT_EQ(frame(c, {{flag, {1}}}).at(1)[0], changed) << "the frames between changed it: the node's copy is older";
}

TEST(TileContinuity, TheContentOfViewsGoneLongIsNotKeptWithoutBound) {
    TileContinuity c;
    auto one_view = views();
    for (std::uint16_t view = 0; view <= max_views + 1; ++view) {
        one_view[0].spec.view_id = view;
        frame(c, {{tile_at(0, 0, 1, view), {1}}}, one_view);
        if (view == max_views) {
            EXPECT_EQ(c.positions_kept(), std::size_t(max_views) + 1) << "the frame's view, and max_views gone ones kept";
        }
    }
    EXPECT_EQ(c.positions_kept(), 1u) << "over that, what is gone is dropped";
}
