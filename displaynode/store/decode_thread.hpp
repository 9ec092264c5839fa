#pragma once
// A display node decodes its remote frames here, on a thread and a pool of
// its own, so that the frame loop (pose ticks, drawing, the swap barrier) never
// waits for a frame's tiles to decode: decoding a 1600² frame takes longer
// than a 60 Hz tick on a few cores, and at the barrier every other node would
// wait for this one. Frames are decoded in the order they came, each with the
// one decoded before it as its predecessor (UNCHANGED tiles need it, and it may
// not have reached the FrameStore yet). At most `max_waiting` frames wait; a
// frame beyond that drops the oldest waiting one, folded into the frame after
// it: the later frame's UNCHANGED tiles take the dropped frame's tiles there,
// and it keeps the rest from the dropped frame's predecessor, so nothing that
// follows is refused and the gateway need not resend (the queue only skips a
// frame, as a slow node should). Frames of other views cannot be folded: the
// dropped one is lost then (the node reports it; the gateway sends the next
// frame whole). Any thread may submit and take; results come out in order.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "displaynode/store/frame_store.hpp"

namespace hrr::displaynode {

class DecodeThread {
public:
    struct Result {
        std::uint64_t number = 0;
        std::shared_ptr<const DecodedFrame> frame;  // null when it did not decode
        std::string error;
    };

    // threads: the decoding pool's parallelism, this thread included (0: every core).
    explicit DecodeThread(unsigned threads = 0, std::size_t max_waiting = 2);
    ~DecodeThread();  // the frame being decoded is finished; those waiting are not
    DecodeThread(const DecodeThread&) = delete;
    DecodeThread& operator=(const DecodeThread&) = delete;

    void submit(MarkedFrame frame);
    // What was decoded (or failed) since the last call, in order (at most max_waiting + 2 are kept); and the
    // frames dropped unseen since: folded into a later one, or lost.
    std::vector<Result> take_done();
    struct Dropped {
        std::uint64_t folded = 0, lost = 0;
    };
    Dropped take_dropped();
    // What it holds now: frames waiting (their tiles as they came), decoding, and decoded but not yet taken
    // (their images), as the FrameStore counts its own.
    FrameStoreHeld held();
    // Until nothing waits or decodes, or it stops.
    void wait_until_idle();
    // Holding, nothing more is taken up to decode (what decodes finishes): for tests, which need frames to wait.
    void hold(bool held);

    // `older`, dropped, into `newer`, the frame right after it: false, and `newer` as it was, when a frame
    // was lost between them, their views differ, or their tiles are of different grids.
    static bool fold(MarkedFrame&& older, MarkedFrame& newer);

private:
    void loop();

    ThreadPool pool_;
    std::size_t max_waiting_;
    std::mutex mutex_;
    std::condition_variable work_;
    std::condition_variable idle_;
    std::deque<MarkedFrame> waiting_;
    std::vector<Result> done_;
    Dropped dropped_;
    bool held_ = false;
    bool decoding_ = false;
    std::uint64_t decoding_bytes_ = 0;  // the tiles of the frame being decoded
    bool stopping_ = false;
    std::shared_ptr<const DecodedFrame> last_;  // the decoding thread's alone: the frame decoded last
    std::thread thread_;                        // last: it starts once the rest exists
};

}  // namespace hrr::displaynode
