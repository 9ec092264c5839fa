#include "displaynode/eye_reprojection.hpp"

namespace hrr::displaynode {

void CpuEyeReprojection::draw(std::span<const DecodedView* const> views, ReprojectionTarget& target, Splat splat, Rgba8 background) {
    // The first view drawn clears the target as it goes (a pass over its memory less).
    bool cleared = false;
    for (const DecodedView* v : views) {
        reprojector_.reproject(*v, target, splat, nullptr, cleared ? std::nullopt : std::optional<Rgba8>(background));
        cleared = true;
    }
    if (!cleared) clear_target(target, background, &pool_);
}

}  // namespace hrr::displaynode
