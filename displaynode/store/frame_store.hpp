#pragma once
// A display node's remote frames (DESIGN.md: FrameStore). A frame is its
// views, its tiles and its mark, in that order (protocol/cluster_messages.hpp);
// it is complete when the mark's tile count matches the tiles that came, and
// then its tiles are decoded, in parallel, into one colour and one depth image
// per view: what reprojection reads. UNCHANGED tiles keep the pixels of the
// same view in the frame just before it (a frame with UNCHANGED tiles and without
// that frame is refused). Views of a number that came
// before start that frame again (the link cut it off). The frame on the screens
// (pin()) is kept, and up to `capacity` complete frames after it (what a slower
// node may still complete), none before it: a frame on the screens is never
// freed under it. The decoding may happen here (on_mark), or
// elsewhere, on another thread (take_marked → decode → add_decoded: the
// agent's DecodeThread, so that its frame loop never waits for it). No MPI,
// no I/O; one thread at a time.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "displaynode/store/frame_decoder.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::displaynode {

// What the store holds now: its queue depth, as /status shows it.
struct FrameStoreHeld {
    std::size_t frames = 0;  // complete frames kept, and the one assembling
    std::uint64_t bytes = 0;  // their decoded images, and the assembling frame's tiles as they came
};

struct FrameStoreCounters {
    std::uint64_t complete = 0;    // frames decoded whole
    std::uint64_t discarded = 0;   // begun and never complete: cut off, or a tile count that did not match
    std::uint64_t refused = 0;     // tiles outside a frame, or frames whose tiles did not decode
    std::uint64_t frames_lost = 0; // frames begun and never complete here: discarded (a cut-off one too), their views or tiles refused (the gateway is told)
};

class FrameStore {
public:
    // A frame's views may hold at most this many pixels (2 GiB of colour and depth): more is refused
    // before anything is allocated.
    static constexpr std::uint64_t max_frame_pixels = std::uint64_t{1} << 28;

    // Keeps the frame on the screens (pin), the newest (the next frame's UNCHANGED tiles may need it), and up
    // to `capacity` frames newer than the one on the screens: those a slower node may still complete, so that
    // it still meets the others on a frame. Frames older than the one on the screens go (the nodes' agreement
    // never goes back); before any is pinned, the newest `capacity` stay.
    FrameStore(ThreadPool& pool, std::size_t capacity = 3);

    void on_views(const protocol::cluster::FrameViews& views);
    void on_tile(protocol::cluster::FrameTile&& tile);
    // The frame's number when it is now complete and decoded; nullopt when it is not (the error, if any,
    // counted and in `why`).
    std::optional<std::uint64_t> on_mark(const protocol::cluster::FrameMark& mark, std::string* why = nullptr);

    // on_mark in parts, for decoding elsewhere: the frame its mark completes (nullopt, counted and in `why`,
    // when it does not), ...
    std::optional<MarkedFrame> take_marked(const protocol::cluster::FrameMark& mark, std::string* why = nullptr);
    // ... decoded (decode_frame, frame_decoder.hpp), and then kept, or counted lost (its decoding failed, or it was never decoded).
    void add_decoded(std::shared_ptr<const DecodedFrame> frame);
    void count_lost(std::uint64_t frames = 1);

    // The complete frame of that number, while it is kept.
    std::shared_ptr<const DecodedFrame> frame(std::uint64_t number) const;
    // Numbers of the complete frames kept, oldest first.
    std::vector<std::uint64_t> complete_numbers() const;
    std::optional<std::uint64_t> newest_complete() const;
    // The frame on the screens: kept, however many newer ones come (a number it does not have: nothing).
    void pin(std::uint64_t number);
    const FrameStoreCounters& counters() const { return counters_; }
    FrameStoreHeld held() const;

private:
    struct Assembling {
        MarkedFrame frame;
        std::uint64_t max_tiles = 0;  // two layers of every view's grid
    };
    void evict();

    ThreadPool& pool_;
    std::size_t capacity_;
    std::optional<Assembling> open_;
    std::map<std::uint64_t, std::shared_ptr<const DecodedFrame>> complete_;
    std::optional<std::uint64_t> pinned_;
    FrameStoreCounters counters_;
};

}  // namespace hrr::displaynode
