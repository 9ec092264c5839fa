#include "tools/probe/test_pattern.hpp"

#include <algorithm>
#include <cmath>

#include "protocol/wire_format.hpp"

namespace hrr::probe {

using namespace protocol;

namespace {

float far_depth(DepthConvention c) { return c == DepthConvention::standard ? 1.0f : 0.0f; }

// Window depth of pixel (px, py): a disc of radius 0.4·min(w, h) whose depth
// runs from the near quarter at its centre to mid-range at its rim.
float pattern_depth(const ViewSpec& view, int px, int py) {
    const double cx = view.width / 2.0, cy = view.height / 2.0;
    const double r = 0.4 * std::min(view.width, view.height);
    const double d = std::hypot(px + 0.5 - cx, py + 0.5 - cy) / r;
    if (d >= 1.0) return far_depth(view.depth_convention);
    const float standard = static_cast<float>(0.25 + 0.25 * d * d);
    return view.depth_convention == DepthConvention::standard ? standard : 1.0f - standard;
}


}  // namespace

std::vector<Message> test_pattern_frame(std::uint64_t frame_id, const ViewRequest& request, const CodecSettings& settings) {
    std::vector<Message> out;
    FrameBegin begin;
    begin.frame_id = frame_id;
    begin.request_id = request.request_id;
    begin.client_time_ns = request.client_time_ns;
    begin.timestep = request.timestep < 0 ? 0 : request.timestep;
    const int tile = settings.tile_size;
    for (const ViewSpec& view : request.views) {
        FrameView fv;
        fv.spec = view;
        fv.background = {0.1f, 0.1f, 0.15f, 1.0f};
        fv.tiles_x = static_cast<std::uint16_t>((view.width + tile - 1) / tile);
        fv.tiles_y = static_cast<std::uint16_t>((view.height + tile - 1) / tile);
        begin.views.push_back(fv);
    }
    out.push_back(begin);
    std::uint32_t tiles = 0;
    const bool may_flag_background = (settings.tile_flags_allowed & tile_flag::background) != 0;
    for (const FrameView& fv : begin.views) {
        const ViewSpec& view = fv.spec;
        for (int ty = 0; ty < fv.tiles_y; ++ty)
            for (int tx = 0; tx < fv.tiles_x; ++tx) {
                Tile depth;
                depth.frame_id = frame_id;
                depth.view_id = view.view_id;
                depth.layer = Layer::depth;
                depth.codec = Codec::f32;
                depth.x = static_cast<std::uint16_t>(tx * tile);
                depth.y = static_cast<std::uint16_t>(ty * tile);
                depth.w = static_cast<std::uint16_t>(std::min(tile, view.width - depth.x));
                depth.h = static_cast<std::uint16_t>(std::min(tile, view.height - depth.y));
                Tile color = depth;
                color.layer = Layer::color;
                color.codec = Codec::rgba8;
                bool all_background = true;
                std::vector<std::uint8_t> depth_bytes;
                for (int y = depth.y; y < depth.y + depth.h; ++y)
                    for (int x = depth.x; x < depth.x + depth.w; ++x) {
                        const float d = pattern_depth(view, x, y);
                        all_background = all_background && d == far_depth(view.depth_convention);
                        WireWriter(depth_bytes).f32(d);
                        color.data.push_back(static_cast<std::uint8_t>(255 * x / view.width));
                        color.data.push_back(static_cast<std::uint8_t>(255 * y / view.height));
                        color.data.push_back(static_cast<std::uint8_t>(d == far_depth(view.depth_convention) ? 40 : 220));
                        color.data.push_back(255);
                    }
                depth.data.assign(depth_bytes.begin(), depth_bytes.end());
                for (Tile* t : {&color, &depth}) {
                    if (all_background && may_flag_background) {
                        t->tile_flags = tile_flag::background;
                        t->data.clear();
                    }
                    t->raw_size = static_cast<std::uint32_t>(t->data.size());
                    out.push_back(std::move(*t));
                    ++tiles;
                }
            }
    }
    out.push_back(FrameEnd{frame_id, tiles, 0.0f, 0.0f, 0.0f});
    return out;
}

}  // namespace hrr::probe
