#pragma once
// A remote frame's way through the gateway (DESIGN.md): link messages → FrameAssembler → Router →
// FrameSink (the MPI fan-out). Tiles are passed on as they arrive (gateway.tiles = forward) or, decoded
// on a thread pool to raw RGBA8/F32, once their frame has ended (decode); the mode changes between
// frames only. A FrameObserver (codecs.auto) sees each frame begin and each of its tiles. No I/O, no clock.

#include <memory>
#include <optional>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/config/cluster_config.hpp"
#include "common/math/vec3.hpp"
#include "gateway/frame_assembler.hpp"
#include "gateway/frame_sink.hpp"
#include "gateway/gateway_stats.hpp"
#include "gateway/router.hpp"

namespace hrr::gateway {

class FrameObserver {
public:
    virtual ~FrameObserver() = default;
    virtual void frame_begun(const protocol::FrameBegin& begin) = 0;
    // A tile of the open frame, before it is passed on.
    virtual void tile_arrived(const protocol::Tile& tile) = 0;
};

class FramePath {
public:
    // `planned`: the screens and nodes tiles are routed to, and the running views (it must outlive this).
    FramePath(const config::ClusterConfig& planned, FrameSink& sink, config::TileHandling tiles);
    void set_tile_handling(config::TileHandling tiles) { next_tiles_ = tiles; }  // from the next frame on
    void set_observer(FrameObserver* observer) { observer_ = observer; }

    // `eyes_middle`: where the head is now (cube faces are routed by what it can see); `layout`: the one
    // the frame's request was planned with.
    void begin(protocol::FrameBegin&& begin, const math::Vec3& eyes_middle, config::Layout layout);
    void tile(protocol::Tile&& tile);
    // FRAME_END: the tiles held for decoding go on, and the frame, when it is complete. The nodes hear of
    // it only at announce(), so that what they are told of is counted before.
    std::optional<CompletedFrame> end(const protocol::FrameEnd& end);
    void announce(const CompletedFrame& done) { sink_.frame_ends(done.number); }
    // The link is down: the open frame will never end. Its number, when there was one (the caller tells the
    // sink, once the count of frames cut off is published).
    std::optional<std::uint64_t> link_lost();

    struct Counters {
        FrameCounters frames;
        std::uint64_t tiles_left_out = 0;  // flagged, or routed to no node
        std::uint64_t tiles_refused = 0;   // did not decode at the gateway (decode mode)
        TileByteCounts color_bytes, depth_bytes;
    };
    Counters counters() const;

private:
    void pass_on(std::uint64_t number, protocol::Tile&& tile);
    void decode_held_tiles();

    const config::ClusterConfig& planned_;
    FrameSink& sink_;
    FrameObserver* observer_ = nullptr;
    FrameAssembler assembler_;
    std::optional<Router> router_;
    std::optional<protocol::FrameBegin> open_begin_;  // the router points into its views
    config::TileHandling next_tiles_;                 // what the next frame uses
    std::unique_ptr<ThreadPool> decode_pool_;         // gateway.tiles = decode, from the frame begun last
    std::vector<protocol::Tile> held_;                // the open frame's tiles, in decode mode
    Counters counters_;
};

}  // namespace hrr::gateway
