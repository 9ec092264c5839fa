#pragma once
// codecs.auto: which codec chain, and in the screens layout which views.scale,
// the gateway asks the remote for. It learns from every complete frame (the
// wire bytes and how long they took to arrive, the bytes each layer's codec
// made of the pixels it carried, the remote's render and encode times) and
// predicts, for every chain the quality floor allows, the remote frame rate
// it would give: one frame per max(remote time, transfer time, the round
// trip plus both shared among the requests in flight). Frames/s come first
// where they cost no pixels: it picks the fastest chain at full scale (among
// chains within 5 % of it, lossless colour, then fewer bytes). Pixels are
// traded for frames/s only below codecs.auto_target_hz: then the scale comes
// down to the largest that reaches it, never below codecs.auto_min_scale, and
// only in steps that pay (frames/s up by at least the square root of the
// pixels lost: a round trip that sets the pace keeps the scale).
// It switches only for a gain over 10 % (or to better quality at the same
// rate), at most every 2 s and after 4 frames of the last choice, so that
// each choice is measured before it is judged.
//
// The link's rate is the median rate frames arrived at over the last 60 s
// when the link set the pace (kept after that, until new ones replace it),
// or the median over 10 s when the remote's coding did, if higher (that is a
// lower bound only). Until the link has been seen to limit, transfers are
// taken as free: a chain that sends more is tried, and once the link has
// shown its limit, that is not forgotten. No I/O, no clock of its own:
// the caller passes the time. Where a chain was not measured yet, figures
// from bench/RESULTS.md stand in.

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "common/config/cluster_config.hpp"

namespace hrr::gateway {

struct AutoChain {
    const char* name;  // as 000_... Table 2 names it (depth/colour)
    config::DepthCodec depth;
    config::EntropyStage depth_entropy;
    config::ColorCodec color;
    config::EntropyStage color_entropy;
};

// The chains codecs.auto chooses among: lossless but for QUANT24's bounded depth error and JPEG's colour.
inline constexpr std::array<AutoChain, 5> auto_chains{{
    {"raw/raw", config::DepthCodec::f32, config::EntropyStage::none, config::ColorCodec::rgba8, config::EntropyStage::none},
    {"Quant+LZ4/LZ4", config::DepthCodec::quant24, config::EntropyStage::lz4, config::ColorCodec::rgba8, config::EntropyStage::lz4},
    {"Quant+Zstd/Zstd", config::DepthCodec::quant24, config::EntropyStage::zstd, config::ColorCodec::rgba8, config::EntropyStage::zstd},
    {"Quant+LZ4/JPEG", config::DepthCodec::quant24, config::EntropyStage::lz4, config::ColorCodec::jpeg, config::EntropyStage::none},
    {"Quant+Zstd/JPEG", config::DepthCodec::quant24, config::EntropyStage::zstd, config::ColorCodec::jpeg, config::EntropyStage::none},
}};

// `codecs` with the chain's four codec keys put in (the rest, jpeg_quality, tile_size, leave_out, kept).
config::CodecConfig with_chain(config::CodecConfig codecs, const AutoChain& chain);
// The chain whose four keys `codecs` has, if any.
std::optional<std::size_t> chain_of(const config::CodecConfig& codecs);

// What one complete frame showed. Sizes count the tiles that carried pixels (flagged tiles aside).
struct FrameObservation {
    std::optional<std::size_t> chain;  // the chain every tile of the frame was coded with; nullopt: mixed or other
    double scale = 1;                  // views.scale its request was planned at
    std::uint64_t whole_pixels = 0;    // of every view of the frame
    std::uint64_t content_pixels = 0;  // of its tiles that carried pixels (one layer's)
    std::uint64_t color_coded = 0, depth_coded = 0;
    std::uint64_t wire_bytes = 0;  // on the link from FRAME_BEGIN to FRAME_END
    double span_s = 0;             // and the time between their arrivals
    double render_ms = 0, composite_ms = 0, encode_ms = 0;  // FRAME_END's
};

struct AutoChoice {
    std::size_t chain = 0;
    double scale = 1;
    double predicted_hz = 0;
    std::string reason;  // for the status page: what limits, and what the runner-up would give
};

class CodecPolicy {
public:
    using Clock = std::chrono::steady_clock;
    struct Floor {
        double min_scale = 0.5;
        double target_hz = 10;
        bool lossy_color = true;
        bool scale_allowed = true;  // views.scale means something only in the screens layout
    };
    // `start`: the chain and scale in force now (the config's, or the first allowed chain).
    CodecPolicy(Floor floor, int requests_in_flight, std::size_t start_chain, double start_scale);

    void observe(const FrameObservation& frame, Clock::time_point now);
    // A new choice when one is due and better by more than 10 %; nullopt to keep the current one.
    std::optional<AutoChoice> decide(Clock::time_point now, std::optional<double> rtt_ms);
    const AutoChoice& current() const { return current_; }
    // Bytes a second the link has been seen to carry; 0 until it was seen to set the pace.
    double link_bytes_per_s() const;
    std::uint64_t switches() const { return switches_; }

    // The prediction for a chain at a scale, from what has been learnt; for tests and the reason text.
    struct Prediction {
        double hz = 0, remote_s = 0, transfer_s = 0, bytes = 0;
    };
    Prediction predict(std::size_t chain, double scale, double rtt_s) const;

private:
    struct LayerFigures {
        double ratio;      // coded / raw (4 bytes a pixel) of the pixels carried
        bool measured = false;
    };
    struct ChainFigures {
        double encode_ms_per_mpix = 0;  // of the pixels carried
        bool measured = false;
    };
    struct LinkSample {
        Clock::time_point at;
        double bytes_per_s;
        bool app_limited;  // the remote's encoding, not the link, set the pace: a lower bound only
    };
    bool allowed(std::size_t chain) const;
    double encode_ms_per_mpix(std::size_t chain) const;
    AutoChoice choose(double rtt_s) const;

    Floor floor_;
    int requests_in_flight_;
    AutoChoice current_;
    // Per layer coding (a depth layer's ratio serves every chain that codes depth alike), per chain.
    std::array<LayerFigures, 3> depth_;  // f32, QUANT24+LZ4, QUANT24+Zstd
    std::array<LayerFigures, 4> color_;  // RGBA8, RGBA8+LZ4, RGBA8+Zstd, JPEG
    std::array<ChainFigures, auto_chains.size()> chains_;
    std::deque<LinkSample> link_;
    double link_limit_ = 0;  // the median rate of the link-limited samples, kept after they age out; 0: never seen
    double content_fraction_ = -1;  // carried pixels / whole pixels; < 0: no frame yet
    double full_pixels_ = 0;        // whole pixels at scale 1
    double remote_ms_per_mpix_ = 0;  // render + composite, of whole pixels
    bool remote_measured_ = false;
    Clock::time_point switched_at_{};
    int frames_since_switch_ = 0;
    std::uint64_t switches_ = 0;
};

}  // namespace hrr::gateway
