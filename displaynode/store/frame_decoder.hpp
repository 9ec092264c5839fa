#pragma once
// A display node's remote frame, from its tiles as they came (MarkedFrame) to one colour and one depth
// image a view (DecodedFrame): what reprojection reads. Every view starts as the same view of the frame
// before (for UNCHANGED tiles), or as background where there is none of its size; then every tile is
// decoded into it, in parallel. No store is touched: any thread (the DecodeThread's, in the agent).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "protocol/messages.hpp"

namespace hrr::displaynode {

struct DecodedView {
    protocol::FrameView view;  // matrices, size, background: what reprojection needs
    Image<Rgba8> color;
    Image<float> depth;
};

struct DecodedFrame {
    std::uint64_t number = 0;  // the gateway's
    std::int32_t timestep = -1;
    bool screen_views = true;  // view i is screen i's own (the `screens` layout), as the gateway said
    std::vector<DecodedView> views;
    const DecodedView* view(std::uint16_t view_id) const;
};

// A frame whose mark came with all its tiles: what decode_frame() needs.
struct MarkedFrame {
    std::uint64_t number = 0;
    protocol::FrameBegin begin;
    bool screen_views = true;
    std::vector<protocol::Tile> tiles;
    // The frame its UNCHANGED tiles keep pixels of: the one before it, unless the frames in between went to
    // no node (the gateway says so in its views) or were folded into it (DecodeThread) and it now keeps
    // those of the one before them.
    std::optional<std::uint64_t> keeps_from;
    std::uint64_t predecessor() const { return keeps_from.value_or(number - 1); }
};

// `marked` decoded into `out` (an error's text, or nullopt) with `previous`, the frame before it if it is at
// hand (for UNCHANGED tiles; another frame is not used).
std::optional<std::string> decode_frame(const MarkedFrame& marked, const DecodedFrame* previous, ThreadPool& pool, DecodedFrame& out);

}  // namespace hrr::displaynode
