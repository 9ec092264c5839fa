// What a node puts on its screens and beside them: asis images scaled to the
// screen, side-by-side stereo, the link-down mark, the swap log with its header
// and rotation, and snapshots of the last presented image.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "displaynode/present/presenter.hpp"
#include "displaynode/reproject/screen_drawing.hpp"
#include "displaynode/present/swap_log.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hrr;
using namespace hrr::displaynode;

namespace {

DecodedView view_of(int width, int height) {
    DecodedView v;
    v.view.spec.width = std::uint16_t(width);
    v.view.spec.height = std::uint16_t(height);
    v.color = Image<Rgba8>(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) v.color.at(x, y) = Rgba8{std::uint8_t(x), std::uint8_t(y), 0, 255};
    return v;
}


}  // namespace

TEST(ScreenImage, AsisScalesTheViewToTheScreenByNearestPixel) {
    const DecodedView v = view_of(4, 2);
    Image<Rgba8> out(8, 4);
    draw_asis(&v, out.view(), {9, 9, 9, 255});
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x) EXPECT_EQ(out.at(x, y), (Rgba8{std::uint8_t(x / 2), std::uint8_t(y / 2), 0, 255})) << x << "," << y;
    Image<Rgba8> same(4, 2);
    draw_asis(&v, same.view(), {});
    EXPECT_EQ(same.at(3, 1), v.color.at(3, 1)) << "at the view's own size, the view itself";
}

TEST(ScreenImage, AsisShowsTheDisplaysBackgroundWhereTheRemoteHasNoSurface) {
    DecodedView v = view_of(4, 2);
    v.view.spec.depth_convention = protocol::DepthConvention::reversed;  // far is 0
    v.view.background = {0.1f, 0.1f, 0.15f, 1.0f};                     // the remote's own, never shown
    v.depth = Image<float>(4, 2, 0.5f);
    v.depth.at(1, 0) = 0.0f;
    Image<Rgba8> out(8, 4);
    draw_asis(&v, out.view(), {9, 9, 9, 255});
    EXPECT_EQ(out.at(2, 0), (Rgba8{9, 9, 9, 255})) << "background: the display's colour";
    EXPECT_EQ(out.at(3, 1), (Rgba8{9, 9, 9, 255}));
    EXPECT_EQ(out.at(0, 0), v.color.at(0, 0)) << "a surface as the remote drew it";
    EXPECT_EQ(out.at(7, 3), v.color.at(3, 1));
}

TEST(ScreenImage, NoViewShowsTheBackground) {
    Image<Rgba8> out(5, 3, Rgba8{1, 2, 3, 4});
    draw_asis(nullptr, out.view(), {9, 8, 7, 255});
    EXPECT_EQ(out.at(4, 2), (Rgba8{9, 8, 7, 255}));
}

TEST(ScreenImage, SideBySideStereoPutsEachEyeInItsHalf) {
    DecodedView left = view_of(2, 2), right = view_of(2, 2);
    right.color.at(0, 0) = Rgba8{200, 0, 0, 255};
    Image<Rgba8> out(8, 4);
    draw_side_by_side(&left, &right, out.view(), {});
    EXPECT_EQ(out.at(0, 0), left.color.at(0, 0));
    EXPECT_EQ(out.at(4, 0), (Rgba8{200, 0, 0, 255}));
    EXPECT_EQ(out.at(7, 3), right.color.at(1, 1));
}

TEST(ScreenImage, TheLinkDownMarkIsSmallAndInTheCorner) {
    Image<Rgba8> out(640, 320, Rgba8{0, 0, 0, 255});
    draw_link_down_mark(out.view());
    std::size_t marked = 0;
    for (int y = 0; y < 320; ++y)
        for (int x = 0; x < 640; ++x) marked += out.at(x, y) != Rgba8{0, 0, 0, 255};
    EXPECT_GT(marked, 0u);
    EXPECT_LT(marked, std::size_t(640) * 320 / 100) << "small: under 1 % of the screen";
    EXPECT_EQ(out.at(639, 319), (Rgba8{0, 0, 0, 255}));
    Image<Rgba8> tiny(3, 3);
    draw_link_down_mark(tiny.view());  // smaller than the mark: clipped, not written outside
}

TEST(SwapLog, HeaderThenALineASwapAndRotationPastItsLimit) {
    const test::TempDir temp("hrr-swaplog");
    const auto dir = temp / "logs";  // not there yet: the log makes it
    {
        SwapLog log((dir / "swaps-{rank}.csv").string(), 3, 100);
        EXPECT_EQ(log.path(), dir / "swaps-3.csv");
        log.swapped(1, 10, 0, -1, 123);
        log.swapped(2, 11, 5, 2, 456);
        for (int i = 0; i < 6; ++i) log.swapped(3 + i, 12 + i, 5, 2, 789);  // past 100 bytes: rotated
    }
    std::ifstream first(dir / "swaps-3.csv.1");
    std::string header, line;
    std::getline(first, header);
    EXPECT_EQ(header, "swap,tick,frame_id,timestep,presented_ns");
    std::getline(first, line);
    EXPECT_EQ(line, "1,10,0,-1,123");
    std::getline(first, line);
    EXPECT_EQ(line, "2,11,5,2,456");
    std::ifstream current(dir / "swaps-3.csv");
    std::getline(current, header);
    EXPECT_EQ(header, "swap,tick,frame_id,timestep,presented_ns") << "a rotated log starts with its header again";
}

TEST(OffscreenPresenter, KeepsTheLastImageOfEachScreenAndWritesThemAsPng) {
    OffscreenPresenter presenter;
    Image<Rgba8> a(4, 4, Rgba8{10, 0, 0, 255}), b(4, 4, Rgba8{20, 0, 0, 255});
    presenter.present("front", a.view(), true);
    presenter.present("front", b.view(), true);
    presenter.present("floor", a.view(), false);  // the first of a screen is kept, drawn anew or not
    ASSERT_TRUE(presenter.last("front"));
    EXPECT_EQ(presenter.last("front")->at(0, 0).r, 20);
    ASSERT_TRUE(presenter.last("floor"));
    EXPECT_EQ(presenter.last("floor")->at(0, 0).r, 10);
    // A tick that did not draw presents the same image again: not copied again (here another, to tell them apart).
    presenter.present("front", a.view(), false);
    EXPECT_EQ(presenter.last("front")->at(0, 0).r, 20);
    EXPECT_FALSE(presenter.last("nowhere"));
    const test::TempDir temp("hrr-snapshots");
    const auto dir = temp / "snapshots";  // not there yet: the presenter makes it
    const auto written = presenter.write_snapshots(dir);
    EXPECT_EQ(written.size(), 2u);
    EXPECT_TRUE(std::filesystem::exists(dir / "front.png"));
    EXPECT_GT(std::filesystem::file_size(dir / "floor.png"), 8u);
}
