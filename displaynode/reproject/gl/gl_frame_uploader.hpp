#pragma once
// A node's frames uploaded to the GPU as they complete, before the nodes agree to show them, on a thread of
// its own with a context that shares the drawing context's objects (000_… §2.4: texture upload is the main
// source of frame-rate jitter; here the frame loop does not wait for it). The drawing thread takes a frame's
// layers once the agreement names that frame, and makes its GPU wait for the upload's fence (not its own
// thread); a frame it finds not uploaded (the first, or one this thread skipped for a newer) it uploads
// itself, as before. Sets of layers pass between the two contexts with a fence each way (GlViewLayers::
// hand_over). Bounded: one frame waits to be uploaded (a newer one replaces it), one is uploaded at a time,
// two are kept uploaded and one free: with the one drawn, at most five sets of layers.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "displaynode/store/frame_store.hpp"
#include "displaynode/reproject/gl/gl_view_layers.hpp"
#include "displaynode/reproject/gl/headless_gl.hpp"

namespace hrr::displaynode::gl {

// Whether `a` is (still or once was) the frame `b` is, by identity, not by address.
bool same_frame(const std::weak_ptr<const DecodedFrame>& a, const std::shared_ptr<const DecodedFrame>& b);

// A frame's views on the GPU, and which layer holds each (given in the order the eyes first drew them).
struct PreparedFrame {
    std::weak_ptr<const DecodedFrame> frame;  // without keeping its images alive
    std::vector<std::optional<std::size_t>> layer_of;
    std::size_t layers_given = 0;
    std::unique_ptr<GlViewLayers> layers;

    bool is(const std::shared_ptr<const DecodedFrame>& other) const;
    // The layer of view `index`, given now where it has none.
    std::size_t layer(std::size_t index);
};

struct UploaderCounters {
    std::uint64_t uploaded = 0;  // frames uploaded ahead
    std::uint64_t taken = 0;     // of those, frames the nodes agreed on: drawn from the layers uploaded ahead
    std::uint64_t replaced = 0;  // given, and replaced by a newer before their upload began
    std::uint64_t failed = 0;    // uploads the GPU refused (then the drawing thread uploads)
};

class GlFrameUploader {
public:
    // Its context shares `drawing`'s objects; the thread starts. Throws std::runtime_error where EGL gives no
    // such context.
    explicit GlFrameUploader(const HeadlessGl& drawing);
    // Stops the thread once its upload in progress is done; the layers it holds are deleted in its context.
    ~GlFrameUploader();
    GlFrameUploader(const GlFrameUploader&) = delete;
    GlFrameUploader& operator=(const GlFrameUploader&) = delete;

    // A frame the nodes may agree on next, and its views to upload, in the order of their layers (indexes into
    // its views; those beyond them left out), with room made for `room_for` layers in all (more views an eye
    // may add). Takes a lock, never waits for an upload.
    void prepare(std::shared_ptr<const DecodedFrame> frame, std::vector<std::size_t> views, std::size_t room_for);
    // The layers of `frame` where they were uploaded, waiting for its upload where that is under way (a frame
    // given and not begun is dropped: the caller uploads it itself); else null. Then a set to upload into,
    // where one is free (else null: the caller makes one). Either way take_over() it in the caller's context
    // before using it. With a context of the share group current (layers of older frames may be deleted).
    std::unique_ptr<PreparedFrame> take(const std::shared_ptr<const DecodedFrame>& frame);
    std::unique_ptr<PreparedFrame> take_free();
    // Layers no more drawn, for later uploads: handed over from the caller's context, which must be current
    // (and deleted there where enough are free).
    void give_back(std::unique_ptr<PreparedFrame> done);
    UploaderCounters counters() const;
    // Why the thread stopped early (a GL error it could not recover from), where it did: then nothing more is
    // uploaded ahead, and the drawing thread uploads every frame itself.
    std::optional<std::string> failure() const;
    // Until nothing waits to be uploaded and no upload runs (tests, benchmarks); false where `limit` passed first.
    bool wait_idle(std::chrono::milliseconds limit) const;

private:
    void run();

    std::unique_ptr<HeadlessGl> context_;
    mutable std::mutex mutex_;
    std::condition_variable wake_;
    mutable std::condition_variable idle_;
    bool stopping_ = false;
    bool busy_ = false;  // an upload runs: of this frame
    std::weak_ptr<const DecodedFrame> in_progress_;
    std::optional<std::string> failure_;
    struct Job {
        std::shared_ptr<const DecodedFrame> frame;
        std::vector<std::size_t> views;
        std::size_t room_for = 0;
    };
    std::optional<Job> pending_;
    std::deque<std::unique_ptr<PreparedFrame>> uploaded_;  // oldest first
    std::vector<std::unique_ptr<PreparedFrame>> free_;
    UploaderCounters counters_;
    std::thread thread_;
};

}  // namespace hrr::displaynode::gl
