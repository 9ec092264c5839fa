#include "displaynode/reproject/eye_reprojection.hpp"

#include "displaynode/reproject/cut_away.hpp"
#include "displaynode/reproject/screen_drawing.hpp"

namespace hrr::displaynode {

void CpuEyeReprojection::draw(const EyeContent& content, ReprojectionTarget& target) {
    // The first view drawn clears the target as it goes (a pass over its memory less).
    bool cleared = false;
    for (const DecodedView* v : content.views) {
        reprojector_.reproject(*v, target, content.splat, nullptr, cleared ? std::nullopt : std::optional<Rgba8>(content.background));
        cleared = true;
    }
    if (!cleared) clear_target(target, content.background, &pool_);
    // Before the cut: what the newest frame no longer shows in front of the plane stays hidden when older views fill the holes.
    last_fill_ = hole_filler_.fill(target, content.views, content.older, content.splat);
    hide_cut_away(target, content.clip_plane, content.background, &pool_);
    if (content.local) content.local->draw(target, pool_, content.wand);
}

void CpuEyeReprojection::draw_asis(const EyeContent& content, ImageView<Rgba8> out) {
    displaynode::draw_asis(content.views.empty() ? nullptr : content.views.front(), out, content.background);
}

}  // namespace hrr::displaynode
