#include "displaynode/store/frame_decoder.hpp"

#include "protocol/codec/frame_decoder.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/tile_codec.hpp"

namespace hrr::displaynode {

using namespace protocol;

const DecodedView* DecodedFrame::view(std::uint16_t view_id) const {
    for (const DecodedView& v : views)
        if (v.view.spec.view_id == view_id) return &v;
    return nullptr;
}

// Every view starts as the same view of the frame before left it (for UNCHANGED tiles), or as background
// where there is none of its size, then every tile is decoded into it.
std::optional<std::string> decode_frame(const MarkedFrame& open, const DecodedFrame* previous, ThreadPool& pool, DecodedFrame& out) {
    out.number = open.number;
    out.timestep = open.begin.timestep;
    out.screen_views = open.screen_views;
    // UNCHANGED means "as in the frame before": only that frame will do, not an older one.
    if (previous && previous->number != open.predecessor()) previous = nullptr;
    for (const Tile& t : open.tiles)
        if ((t.tile_flags & tile_flag::unchanged) && (!previous || !previous->view(t.view_id)))
            return "UNCHANGED tiles of view " + std::to_string(t.view_id) + " without frame " + std::to_string(open.predecessor()) + " to keep";
    for (const FrameView& v : open.begin.views) {
        DecodedView d{v, {}, {}};
        const DecodedView* before = previous ? previous->view(v.spec.view_id) : nullptr;
        if (before && before->color.width() == v.spec.width && before->color.height() == v.spec.height &&
            before->view.spec.depth_convention == v.spec.depth_convention) {
            d.color = before->color;
            d.depth = before->depth;
        } else {
            d.color = Image<Rgba8>(v.spec.width, v.spec.height, codec::to_rgba8(v.background));
            d.depth = Image<float>(v.spec.width, v.spec.height, codec::far_depth(v.spec.depth_convention));
        }
        out.views.push_back(std::move(d));
    }
    std::vector<codec::ViewTarget> targets;
    for (DecodedView& d : out.views)
        targets.push_back({d.color.view(), d.depth.view(), d.view.spec.depth_convention, codec::to_rgba8(d.view.background)});
    const auto error = codec::decode_tiles(pool, open.tiles, [&](std::uint16_t view_id) -> codec::ViewTarget* {
        for (std::size_t i = 0; i < out.views.size(); ++i)
            if (out.views[i].view.spec.view_id == view_id) return &targets[i];
        return nullptr;
    });
    if (error) return error->text;
    return std::nullopt;
}

}  // namespace hrr::displaynode
