#pragma once
// A reprojection's target images for a view, cleared to `clear` (the tests' own background colour).
#include "common/image/image.hpp"
#include "displaynode/reproject/reprojection.hpp"

namespace hrr::test {

struct TargetImages {
    Image<Rgba8> color;
    Image<float> depth;
    displaynode::ReprojectionTarget t;
    TargetImages(const protocol::ViewSpec& spec, Rgba8 clear)
        : color(spec.width, spec.height), depth(spec.width, spec.height), t{color.view(), depth.view(), spec} {
        displaynode::clear_target(t, clear);
    }
};

}  // namespace hrr::test
