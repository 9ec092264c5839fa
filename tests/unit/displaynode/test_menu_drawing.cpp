// The wand's menu on a node (displaynode/menu/): the panel where views::MenuPanel placed it, its text set
// in the build's font, the highlighted row lit, the cursor where the ray meets it, drawn at the image's
// own resolution; nothing of it when it is behind the eye or the eye lies in its plane.
#include <gtest/gtest.h>

#include "common/math/camera.hpp"
#include "displaynode/menu/menu_overlay.hpp"
#include "displaynode/menu/menu_texture.hpp"
#include "tests/support/test_views.hpp"
#include "views/depth_convention.hpp"
#include "views/menu_panel.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using protocol::cluster::MenuShown;

namespace {
const math::Vec3 eyes{0, 1.6, 0};

MenuShown three_entries(std::optional<std::size_t> highlighted) {
    return {views::MenuPanel::placed_for(math::translation(0, 1.6, 0), eyes),
            "Timestep 1 of 4",
            {{"Play", false, false}, {"Show wheels", true, true}, {"Close menu", false, false}},
            highlighted,
            std::array<double, 2>{0.0, 0.0}};
}

std::size_t bright(const Image<Rgba8>& image) {
    std::size_t n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const Rgba8 p = image.at(x, y);
            n += p.r > 200 && p.g > 200 && p.b > 200;
        }
    return n;
}
}  // namespace

TEST(MenuDrawing, ThePanelShowsWhereItWasPlacedWithItsTextAndCursorAtTheImagesResolution) {
    MenuTexture texture;
    ASSERT_FALSE(texture.font_problem()) << *texture.font_problem();
    const protocol::ViewSpec eye = test::camera(300, eyes, true);
    const MenuShown menu = three_entries(1);
    Image<Rgba8> image(300, 300, Rgba8{0, 0, 0, 255});
    const std::size_t drawn = draw_menu(image.view(), eye, menu, texture.image_for(menu));
    EXPECT_GT(drawn, 3000u);
    // The panel's centre, 0.55 m ahead and 0.12 m down: the cursor is there.
    const math::Vec4 clip = math::transform(math::multiply(eye.projection, eye.view), {0, 1.6 - 0.12, -0.55, 1});
    const int cx = int(views::window_x(clip[0] / clip[3], 300)), cy = int(views::window_y(clip[1] / clip[3], 300));
    EXPECT_EQ(image.at(cx, cy), (Rgba8{255, 150, 50, 255})) << "the cursor";
    EXPECT_EQ(image.at(cx, 20), (Rgba8{0, 0, 0, 255})) << "above the panel: untouched";
    EXPECT_GT(bright(image), 60u) << "the labels' light text";
    // Twice the resolution: four times the pixels, the text as sharp as the screen.
    Image<Rgba8> twice(600, 600, Rgba8{0, 0, 0, 255});
    const std::size_t drawn_twice = draw_menu(twice.view(), eye, menu, texture.image_for(menu));
    EXPECT_NEAR(double(drawn_twice) / double(drawn), 4.0, 0.2);
    EXPECT_GT(bright(twice), 3 * bright(image));
}

TEST(MenuDrawing, TheHighlightedRowIsLitAndTheTextureIsMadeAgainOnlyForWhatItShows) {
    MenuTexture texture;
    const Image<Rgba8> lit_first = texture.image_for(three_entries(0));
    const Image<Rgba8> lit_second = texture.image_for(three_entries(1));
    std::size_t differ = 0;
    for (int y = 0; y < lit_first.height(); ++y)
        for (int x = 0; x < lit_first.width(); ++x) differ += !(lit_first.at(x, y) == lit_second.at(x, y));
    EXPECT_GT(differ, std::size_t(lit_first.width()) * 20) << "two rows change";
    MenuShown moved = three_entries(1);
    moved.cursor = std::array<double, 2>{0.1, 0.0};
    moved.panel_to_room = math::translation(1, 0, 0);
    const Image<Rgba8>& same = texture.image_for(moved);
    EXPECT_EQ(same.width(), lit_second.width());
    for (int y = 0; y < same.height(); y += 7)
        for (int x = 0; x < same.width(); x += 7) ASSERT_EQ(same.at(x, y), lit_second.at(x, y));
}

TEST(MenuDrawing, NothingIsDrawnBehindTheEyeOrWithTheEyeInThePanelsPlane) {
    MenuTexture texture;
    const MenuShown menu = three_entries(std::nullopt);
    protocol::ViewSpec back = test::camera(200, eyes, true);
    back.view = math::look_at(eyes, {0, 1.6, 1}, {0, 1, 0});  // looking along +z, the panel behind
    Image<Rgba8> image(200, 200, Rgba8{0, 0, 0, 255});
    EXPECT_EQ(draw_menu(image.view(), back, menu, texture.image_for(menu)), 0u);
    protocol::ViewSpec edge = test::camera(200, {0, 1.6 - 0.12, -0.55 + 0.0}, true);
    edge.view = math::look_at({0, 1.6 - 0.12, -0.55}, {1, 1.6 - 0.12, -0.55}, {0, 1, 0});  // the eye on the panel, looking along it
    EXPECT_EQ(draw_menu(image.view(), edge, menu, texture.image_for(menu)), 0u);
    MenuTexture no_font("/nonexistent/font.ttf");
    ASSERT_TRUE(no_font.font_problem());
    EXPECT_GT(draw_menu(image.view(), test::camera(200, eyes, true), menu, no_font.image_for(menu)), 0u) << "rows without text, still";
}
