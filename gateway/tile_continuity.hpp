#pragma once
// Which tiles each display node holds from its frame before, so that a tile
// the remote flagged UNCHANGED ("as in the view's previous frame", PROTOCOL.md)
// reaches a node as that flag only where the node's previous frame has that
// tile's pixels. Elsewhere the node gets the tile's last content, kept here
// from the frame that carried it:
// - a node that lost the frame before (its stats said it could not complete
//   it; a link cut ended it) would otherwise refuse this frame (a frame with
//   UNCHANGED tiles needs its predecessor), and every later one, each needing
//   the one before: it would never show a frame again, and the frame agreement
//   would hold every other node back with it;
// - a frame that went to no node (a node's queue was full) changed some tiles
//   the nodes never got: the next frame keeps the pixels of the last frame
//   they got (cluster::FrameViews::keeps_from), and gets the content of the
//   positions the frames between changed (only those: the rest the nodes hold);
// - a node that was not routed the tile in the frame before (cube layouts
//   route tile by tile, and a turning head brings new tiles into a node's
//   screens) would otherwise show that tile's pixels of some older frame.
// A tile that does not decode on a node stays the content kept for its
// position until the remote sends that position anew: a node that needs it
// then refuses the frames that need it, as it would refuse the tile itself.
// No MPI, no locks, one thread: the fan-out owns it.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "protocol/messages.hpp"

namespace hrr::gateway {

class TileContinuity {
public:
    // A frame begins, its views as rendered. A view whose size or depth convention changed starts
    // without a previous frame on the nodes (their FrameStore), so no node holds any of its tiles; a
    // view absent from it keeps its content kept, for when it comes back.
    void frame_begins(std::span<const protocol::FrameView> views);
    // Once per tile of the frame, before for_node: a tile with pixels (or BACKGROUND, whole in itself)
    // becomes its position's last content.
    void remember(const std::shared_ptr<const protocol::Tile>& tile);
    // What node `rank`, to which the tile is routed, gets for it: the tile itself, or for an UNCHANGED
    // tile that the node does not hold, the position's last content (the flag, when none is kept).
    const std::shared_ptr<const protocol::Tile>& for_node(int rank, const std::shared_ptr<const protocol::Tile>& tile);
    // The frame now open goes to no node: what each node holds stays its own, less the positions this
    // frame gives new content (kept here, for the next frame's UNCHANGED tiles there). Before its tiles.
    void frame_refused();
    // The frame is complete: what each node was given of it is what it holds for the next (a frame that
    // went to no node: what they held, less what it changed).
    void frame_ends();
    // Node `rank` will not have the frame before the next one: it holds nothing. Said while a frame is
    // open, after the node was given UNCHANGED flags of it (which needed the frame it lost), that frame is
    // lost to it as well: the one after it goes whole too.
    void node_lost_frame(int rank);
    // The frame was cut off: its tiles may have replaced content that the nodes never got, and what
    // the remote marks UNCHANGED next refers to tiles that never came. Nothing is kept.
    void forget();

    std::size_t positions_kept() const { return content_.size(); }

private:
    // view id, layer, x, y: a tile position; w and h are checked against the content kept.
    using Position = std::uint64_t;
    static Position position_of(const protocol::Tile& tile);
    void clear_frame_now();  // what is said of the frame now: nothing, at its start and end
    struct Geometry {
        int width = 0, height = 0;
        protocol::DepthConvention depth_convention{};
        int tiles_x = 0, tiles_y = 0;  // the tile grid: another tile size
        bool operator==(const Geometry&) const = default;
    };

    std::unordered_map<Position, std::shared_ptr<const protocol::Tile>> content_;
    std::map<int, std::unordered_set<Position>> held_;    // by the node, from its frame before
    std::map<int, std::unordered_set<Position>> given_;   // to the node, in the frame now
    std::unordered_set<int> flagged_;                      // given an UNCHANGED flag in the frame now
    std::unordered_set<int> doomed_;                       // lost their frame before after that: lose this one too
    bool refused_ = false;                                 // the frame now goes to no node
    std::unordered_set<Position> changed_;                 // given new content by the frame now, when refused
    std::map<std::uint16_t, Geometry> geometry_;          // of each view as last seen (the frame now's, and gone ones)
};

}  // namespace hrr::gateway
