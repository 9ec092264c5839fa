#pragma once
// The wand's menu panel as an image (CONFIG.md §4a), its text set with FreeType in the font the build
// found (DejaVu Sans from fonts-dejavu-core): a title row, then one row an entry, the highlighted one
// lit, a toggle's box ticked when on. Made at texels_per_m, sharp enough for a screen's full resolution
// at the panel's distance (0.55 m ahead: a 0.6 mm texel is under a 4K wall's pixel there), and made again
// only when what it shows changes. Without the font, the rows are drawn without their text and that is
// said once in the log: a missing font never stops a node.

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/image/image.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::displaynode {

// `over` laid on `under` by coverage `a` (0…255); the result as opaque as the more opaque of the two.
inline Rgba8 blended(Rgba8 over, int a, Rgba8 under) {
    const auto mix = [a](int o, int u) { return std::uint8_t((o * a + u * (255 - a)) / 255); };
    return {mix(over.r, under.r), mix(over.g, under.g), mix(over.b, under.b), std::max(under.a, std::uint8_t(a))};
}

class MenuTexture {
public:
    static constexpr double texels_per_m = 1600;
    // `font`: a TrueType file; empty: the build's.
    explicit MenuTexture(std::string font = {});
    ~MenuTexture();
    MenuTexture(const MenuTexture&) = delete;
    MenuTexture& operator=(const MenuTexture&) = delete;

    // The panel for `menu` (its panel_to_room and cursor aside), made again only when the rest changed.
    const Image<Rgba8>& image_for(const protocol::cluster::MenuShown& menu);
    // Whether text can be set (the font loaded); otherwise why not.
    const std::optional<std::string>& font_problem() const { return font_problem_; }

private:
    struct Glyph {
        Image<std::uint8_t> coverage;
        int left = 0, top = 0, advance = 0;
    };
    const Glyph* glyph(char c);
    void text(std::string_view s, int x, int baseline, Rgba8 color, int right_edge);
    void make(const protocol::cluster::MenuShown& menu);

    struct Face;
    std::unique_ptr<Face> face_;
    std::optional<std::string> font_problem_;
    std::map<char, Glyph> glyphs_;
    std::optional<protocol::cluster::MenuShown> made_for_;  // panel_to_room and cursor cleared
    Image<Rgba8> image_;
};

}  // namespace hrr::displaynode
