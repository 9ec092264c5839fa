#pragma once
// The wand's menu over an eye's image (CONFIG.md §4a), at the image's own resolution — after the views
// and the local layer, and after the scaling of views.scale, so its text is as sharp as the screen. Each
// pixel the panel covers takes the panel's texel where the pixel's ray meets it (the inverse of the
// panel plane's projection, a homography; bilinear), blended by its opacity, and the wand's cursor.
// The panel floats before the user, nearer than anything the menu would be read against: it is drawn
// over all, not depth-tested.

#include "common/image/image.hpp"
#include "displaynode/menu/menu_texture.hpp"
#include "protocol/cluster_messages.hpp"
#include "protocol/messages.hpp"

namespace hrr::displaynode {

// `eye`: the eye's projection and view (its width and height may differ from the image's: only the
// matrices count). Pixels drawn; 0 where the panel is not in view or the matrices are singular.
std::size_t draw_menu(ImageView<Rgba8> image, const protocol::ViewSpec& eye, const protocol::cluster::MenuShown& menu,
                      const Image<Rgba8>& panel);

}  // namespace hrr::displaynode
