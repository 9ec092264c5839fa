#include "displaynode/menu/menu_texture.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>

#include "views/menu_panel.hpp"

#ifndef HRR_MENU_FONT
#define HRR_MENU_FONT ""
#endif

namespace hrr::displaynode {

using views::MenuPanel;

namespace {
constexpr Rgba8 panel_color{30, 40, 62, 235}, title_color{235, 200, 110, 255}, text_color{235, 238, 245, 255};
constexpr Rgba8 highlight_color{70, 110, 190, 245}, box_color{190, 200, 215, 255}, tick_color{120, 230, 140, 255};

int texels(double metres) { return int(std::lround(metres * MenuTexture::texels_per_m)); }

void fill(Image<Rgba8>& image, int x0, int y0, int x1, int y1, Rgba8 color) {
    for (int y = std::max(0, y0); y < std::min(image.height(), y1); ++y)
        for (int x = std::max(0, x0); x < std::min(image.width(), x1); ++x) image.at(x, y) = color;
}
}  // namespace

struct MenuTexture::Face {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    ~Face() {
        if (face) FT_Done_Face(face);
        if (library) FT_Done_FreeType(library);
    }
};

MenuTexture::MenuTexture(std::string font) : face_(std::make_unique<Face>()) {
    if (font.empty()) font = HRR_MENU_FONT;
    if (font.empty()) font_problem_ = "no font was found when this was built (fonts-dejavu-core): the menu's text is left out";
    else if (FT_Init_FreeType(&face_->library) != 0) font_problem_ = "FreeType did not start: the menu's text is left out";
    else if (FT_New_Face(face_->library, font.c_str(), 0, &face_->face) != 0) {
        face_->face = nullptr;
        font_problem_ = "the font " + font + " did not load: the menu's text is left out";
    } else if (FT_Set_Pixel_Sizes(face_->face, 0, FT_UInt(texels(MenuPanel::row_m * 0.55))) != 0) {
        font_problem_ = "the font " + font + " has no size for the menu: its text is left out";
    }
}

MenuTexture::~MenuTexture() = default;

const MenuTexture::Glyph* MenuTexture::glyph(char c) {
    if (font_problem_ || !face_->face) return nullptr;
    if (const auto it = glyphs_.find(c); it != glyphs_.end()) return &it->second;
    if (FT_Load_Char(face_->face, FT_ULong(static_cast<unsigned char>(c)), FT_LOAD_RENDER) != 0) return nullptr;
    const FT_GlyphSlot slot = face_->face->glyph;
    const FT_Bitmap& bitmap = slot->bitmap;
    Glyph g{Image<std::uint8_t>(int(bitmap.width), int(bitmap.rows)), slot->bitmap_left, slot->bitmap_top, int(slot->advance.x >> 6)};
    for (int y = 0; y < int(bitmap.rows); ++y)
        for (int x = 0; x < int(bitmap.width); ++x) g.coverage.at(x, y) = bitmap.buffer[std::ptrdiff_t(y) * bitmap.pitch + x];
    return &glyphs_.emplace(c, std::move(g)).first->second;
}

void MenuTexture::text(std::string_view s, int x, int baseline, Rgba8 color, int right_edge) {
    for (char c : s) {
        const Glyph* g = glyph(c);
        if (!g) continue;
        if (x + g->advance > right_edge) return;  // what does not fit is left out, never drawn over the edge
        for (int gy = 0; gy < g->coverage.height(); ++gy)
            for (int gx = 0; gx < g->coverage.width(); ++gx) {
                const int px = x + g->left + gx, py = baseline - g->top + gy;
                if (px < 0 || py < 0 || px >= image_.width() || py >= image_.height()) continue;
                Rgba8& p = image_.at(px, py);
                p = blended(color, g->coverage.at(gx, gy), p);
            }
        x += g->advance;
    }
}

void MenuTexture::make(const protocol::cluster::MenuShown& menu) {
    const std::size_t n = menu.entries.size();
    const int width = texels(MenuPanel::width_m), height = texels(MenuPanel::height_m(n));
    if (image_.width() != width || image_.height() != height) image_ = Image<Rgba8>(width, height);
    fill(image_, 0, 0, width, height, panel_color);
    // Panel coordinates (centre origin, y up) to texel rows (top first).
    const auto column = [&](double x) { return texels(x + MenuPanel::width_m / 2); };
    const auto row = [&](double y) { return texels(MenuPanel::height_m(n) / 2 - y); };
    const int row_texels = texels(MenuPanel::row_m), margin = texels(MenuPanel::margin_m);
    const int baseline_offset = int(row_texels * 0.72);
    text(menu.title, margin, margin + baseline_offset, title_color, width - margin);
    for (std::size_t i = 0; i < n; ++i) {
        const auto r = MenuPanel::entry_rect(i, n);
        const int x0 = column(r[0]), x1 = column(r[2]), y0 = row(r[3]), y1 = row(r[1]);
        if (menu.highlighted == i) fill(image_, x0, y0, x1, y1, highlight_color);
        int x = x0 + margin / 2;
        const auto& e = menu.entries[i];
        if (e.toggle) {
            const int box = int(row_texels * 0.5), top = y0 + (row_texels - box) / 2;
            fill(image_, x, top, x + box, top + box, box_color);
            fill(image_, x + 3, top + 3, x + box - 3, top + box - 3, e.on ? tick_color : panel_color);
            x += box + margin / 2;
        }
        text(e.label, x, y0 + baseline_offset, text_color, x1 - margin / 2);
    }
}

const Image<Rgba8>& MenuTexture::image_for(const protocol::cluster::MenuShown& menu) {
    protocol::cluster::MenuShown key = menu;
    key.panel_to_room = math::identity();
    key.cursor.reset();
    if (made_for_ != key) {
        make(menu);
        made_for_ = std::move(key);
    }
    return image_;
}

}  // namespace hrr::displaynode
