#pragma once
// codecs.auto while the gateway runs (CONFIG.md §3): CodecPolicy fed with what each frame showed — the
// bytes of each layer, the pixels carried, the link's bytes and time across the frame, the remote's own
// times — and its choice of chain and (in the `screens` layout) views.scale laid over the running
// settings. It watches the frame path as a FrameObserver; the gateway asks it what to run and applies
// what it chooses. No I/O.

#include <functional>
#include <optional>

#include "common/config/cluster_config.hpp"
#include "common/time/clock.hpp"
#include "gateway/codec_policy.hpp"
#include "gateway/frame_path.hpp"
#include "gateway/gateway_stats.hpp"
#include "gateway/request_loop.hpp"

namespace hrr::gateway {

class AutoCodecs final : public FrameObserver {
public:
    using Clock = SteadyClock;
    // `bytes_in`: the link's bytes so far; `now`: the clock frames are timed with.
    AutoCodecs(std::function<std::uint64_t()> bytes_in, NowFunction now) : bytes_in_(std::move(bytes_in)), now_(std::move(now)) {}

    // Starts over from `codecs` and `views` (off when codecs.auto is): what it learnt is forgotten.
    void restart(const config::CodecConfig& codecs, const config::ViewsConfig& views, int requests_in_flight);
    bool on() const { return policy_.has_value(); }
    // The codecs and views as they run: the configured ones, with codecs.auto's chain and scale while it is on.
    config::CodecConfig codecs(const config::CodecConfig& configured) const;
    config::ViewsConfig views(const config::ViewsConfig& configured) const;

    void frame_begun(const protocol::FrameBegin& begin) override;
    void tile_arrived(const protocol::Tile& tile) override;
    // FRAME_END came (before any decoding at the gateway): the frame's link time and bytes end here.
    void frame_ending();
    // The frame was complete: learnt from, when it was begun under the running policy and planned with the
    // running layout; a new choice when one is due.
    std::optional<AutoChoice> frame_complete(const protocol::FrameEnd& end, const RequestShape& shape, config::Layout running_layout,
                                             std::optional<double> rtt_ms);
    // The link went down: the open frame teaches nothing.
    void frame_lost() { open_.valid = false; }
    std::optional<AutoCodecFigures> figures() const { return figures_; }

private:
    std::function<std::uint64_t()> bytes_in_;
    NowFunction now_;
    std::optional<CodecPolicy> policy_;
    struct OpenFrame {
        Clock::time_point begun, ended;
        std::uint64_t bytes_in_at_begin = 0, bytes_in_at_end = 0;
        FrameObservation seen;
        protocol::CodecSettings expected;  // what the policy's chain codes tiles with
        bool one_chain = true;             // every tile so far coded so
        bool valid = false;                // begun under the running policy
    } open_;
    std::optional<AutoCodecFigures> figures_;
};

}  // namespace hrr::gateway
