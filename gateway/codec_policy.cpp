#include "gateway/codec_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace hrr::gateway {

namespace {

using config::ColorCodec;
using config::DepthCodec;
using config::EntropyStage;

constexpr double learning_rate = 0.3;  // of each new frame's figure against what was learnt
constexpr double tie = 0.05;           // chains this close in frame rate count as equal: quality decides
constexpr double worth_a_switch = 0.10;
constexpr auto dwell = std::chrono::seconds(2);
constexpr int dwell_frames = 4;
constexpr auto app_limited_window = std::chrono::seconds(10);
constexpr auto link_limited_window = std::chrono::seconds(60);

std::size_t depth_coding(const AutoChain& c) {
    if (c.depth == DepthCodec::f32) return 0;
    return c.depth_entropy == EntropyStage::zstd ? 2 : 1;
}

std::size_t color_coding(const AutoChain& c) {
    if (c.color == ColorCodec::jpeg) return 3;
    return c.color_entropy == EntropyStage::lz4 ? 1 : c.color_entropy == EntropyStage::zstd ? 2 : 0;
}

// Before a chain is measured: sizes from the e2e CAVE run and codec_bench's motorbike, encoding
// from codec_bench's one-thread rates (ms per MPix), both in bench/RESULTS.md.
constexpr std::array<double, 3> depth_ratio_prior{1.0, 0.13, 0.09};
constexpr std::array<double, 4> color_ratio_prior{1.0, 0.17, 0.10, 0.06};
constexpr std::array<double, 3> depth_cost_prior{0.25, 2.1, 4.9};
constexpr std::array<double, 4> color_cost_prior{0.25, 2.0, 5.0, 6.6};

double prior_cost(std::size_t chain) {
    const AutoChain& c = auto_chains[chain];
    return depth_cost_prior[depth_coding(c)] + color_cost_prior[color_coding(c)];
}

void learn(double& value, bool& measured, double sample) {
    value = measured ? value + learning_rate * (sample - value) : sample;
    measured = true;
}

bool lossless_color(std::size_t chain) { return auto_chains[chain].color != ColorCodec::jpeg; }

// FRAME_END's times come off the wire as f32: a frame with one that is not a time (over 10 s, or
// not a number) teaches nothing about the remote's times.
bool plausible_ms(double ms) { return std::isfinite(ms) && ms >= 0 && ms <= 10000; }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

config::CodecConfig with_chain(config::CodecConfig codecs, const AutoChain& chain) {
    codecs.depth = chain.depth;
    codecs.depth_entropy = chain.depth_entropy;
    codecs.color = chain.color;
    codecs.color_entropy = chain.color_entropy;
    return codecs;
}

std::optional<std::size_t> chain_of(const config::CodecConfig& c) {
    for (std::size_t i = 0; i < auto_chains.size(); ++i) {
        const AutoChain& a = auto_chains[i];
        if (c.depth == a.depth && c.depth_entropy == a.depth_entropy && c.color == a.color && c.color_entropy == a.color_entropy) return i;
    }
    return std::nullopt;
}

CodecPolicy::CodecPolicy(Floor floor, int requests_in_flight, std::size_t start_chain, double start_scale)
    : floor_(floor), requests_in_flight_(std::max(1, requests_in_flight)) {
    current_.chain = std::min(start_chain, auto_chains.size() - 1);
    current_.scale = start_scale;
    current_.reason = "the configured chain, until frames have been measured";
    for (std::size_t i = 0; i < depth_.size(); ++i) depth_[i].ratio = depth_ratio_prior[i];
    for (std::size_t i = 0; i < color_.size(); ++i) color_[i].ratio = color_ratio_prior[i];
}

void CodecPolicy::observe(const FrameObservation& f, Clock::time_point now) {
    if (f.whole_pixels == 0 || f.scale <= 0) return;
    const bool times = plausible_ms(f.render_ms) && plausible_ms(f.composite_ms) && plausible_ms(f.encode_ms);
    const bool of_current = f.chain == current_.chain && std::abs(f.scale - current_.scale) < 1e-9;
    if (of_current) ++frames_since_switch_;  // a choice is judged on its own frames only
    const double whole_mpix = double(f.whole_pixels) / 1e6;
    const double fraction = double(std::min(f.content_pixels, f.whole_pixels)) / double(f.whole_pixels);
    bool known = content_fraction_ >= 0;
    learn(content_fraction_, known, fraction);
    full_pixels_ = double(f.whole_pixels) / (f.scale * f.scale);
    if (times) learn(remote_ms_per_mpix_, remote_measured_, (f.render_ms + f.composite_ms) / whole_mpix);

    // A frame's bytes over the time they took to arrive is the link's rate when the link set the pace;
    // when the remote's encoding did (the tiles came as fast as they were coded), it is a lower bound.
    if (times && f.wire_bytes >= 16384 && f.span_s > 0.0005) {
        const bool app_limited = f.span_s < 1.3 * f.encode_ms / 1000 + 0.002;
        link_.push_back({now, double(f.wire_bytes) / f.span_s, app_limited});
    }
    std::erase_if(link_, [&](const LinkSample& s) { return now - s.at > (s.app_limited ? app_limited_window : link_limited_window); });
    std::vector<double> limited;
    for (const LinkSample& s : link_)
        if (!s.app_limited) limited.push_back(s.bytes_per_s);
    if (!limited.empty()) link_limit_ = median(std::move(limited));  // kept when the samples age out: the link does not forget its limit

    if (times && f.chain && *f.chain < auto_chains.size() && f.content_pixels > 0) {
        const AutoChain& c = auto_chains[*f.chain];
        const double raw = double(f.content_pixels) * 4;
        learn(depth_[depth_coding(c)].ratio, depth_[depth_coding(c)].measured, double(f.depth_coded) / raw);
        learn(color_[color_coding(c)].ratio, color_[color_coding(c)].measured, double(f.color_coded) / raw);
        ChainFigures& figures = chains_[*f.chain];
        learn(figures.encode_ms_per_mpix, figures.measured, f.encode_ms / (double(f.content_pixels) / 1e6));
    }
}

double CodecPolicy::link_bytes_per_s() const {
    if (link_limit_ <= 0) return 0;
    // Medians, so that one frame read in a burst after a stall cannot pass for the link's rate.
    std::vector<double> lower_bounds;
    for (const LinkSample& s : link_)
        if (s.app_limited) lower_bounds.push_back(s.bytes_per_s);
    return std::max(link_limit_, median(std::move(lower_bounds)));
}

bool CodecPolicy::allowed(std::size_t chain) const { return floor_.lossy_color || lossless_color(chain); }

double CodecPolicy::encode_ms_per_mpix(std::size_t chain) const {
    if (chains_[chain].measured) return chains_[chain].encode_ms_per_mpix;
    // Scaled from the measured chain that costs most (the cheap ones are mostly fixed overhead).
    std::optional<std::size_t> reference;
    for (std::size_t i = 0; i < chains_.size(); ++i)
        if (chains_[i].measured && (!reference || prior_cost(i) > prior_cost(*reference))) reference = i;
    if (!reference) return prior_cost(chain);
    return chains_[*reference].encode_ms_per_mpix * prior_cost(chain) / prior_cost(*reference);
}

CodecPolicy::Prediction CodecPolicy::predict(std::size_t chain, double scale, double rtt_s) const {
    const AutoChain& c = auto_chains[chain];
    const double pixels = full_pixels_ * scale * scale;
    const double carried = pixels * (content_fraction_ < 0 ? 1.0 : content_fraction_);
    Prediction p;
    p.bytes = carried * 4 * (depth_[depth_coding(c)].ratio + color_[color_coding(c)].ratio);
    p.remote_s = (remote_ms_per_mpix_ * pixels / 1e6 + encode_ms_per_mpix(chain) * carried / 1e6) / 1000;
    const double bandwidth = link_bytes_per_s();
    p.transfer_s = bandwidth > 0 ? p.bytes / bandwidth : 0;
    // Requests in flight overlap the round trip with the remote's work and the transfer, not these two with each other.
    const double period = std::max({p.remote_s, p.transfer_s, (rtt_s + p.remote_s + p.transfer_s) / requests_in_flight_, 1e-4});
    p.hz = 1 / period;
    return p;
}

AutoChoice CodecPolicy::choose(double rtt_s) const {
    struct Candidate {
        std::size_t chain;
        double scale;
        Prediction p;
    };
    auto best_at = [&](double scale) {
        std::vector<Candidate> all;
        for (std::size_t i = 0; i < auto_chains.size(); ++i)
            if (allowed(i)) all.push_back({i, scale, predict(i, scale, rtt_s)});
        const double fastest = std::max_element(all.begin(), all.end(), [](auto& a, auto& b) { return a.p.hz < b.p.hz; })->p.hz;
        Candidate best = all.front();
        bool have = false;
        for (const Candidate& c : all) {
            if (c.p.hz < fastest * (1 - tie)) continue;
            const bool better = !have || (lossless_color(c.chain) && !lossless_color(best.chain)) ||
                                (lossless_color(c.chain) == lossless_color(best.chain) && c.p.bytes < best.p.bytes);
            if (better) best = c, have = true;
        }
        return best;
    };
    auto link_bound = [](const Candidate& c) { return c.p.transfer_s > 1.05 * c.p.remote_s; };

    std::vector<double> scales{floor_.scale_allowed ? 1.0 : current_.scale};
    if (floor_.scale_allowed)
        for (double s = 0.9; s > floor_.min_scale + 1e-9; s -= 0.1) scales.push_back(s);
    if (floor_.scale_allowed && floor_.min_scale < 1) scales.push_back(floor_.min_scale);

    const Candidate full = best_at(scales.front());
    Candidate pick = full;
    // Fewer pixels only below the target rate: the largest scale that reaches it, for a real gain, and
    // each step down only while it pays: frames/s up by at least the square root of the pixels' loss
    // (a round trip that sets the pace gains little from fewer pixels, so the scale stays).
    if (scales.size() > 1 && full.p.hz < floor_.target_hz) {
        for (std::size_t i = 1; i < scales.size(); ++i) {
            const Candidate next = best_at(scales[i]);
            if (next.p.hz < pick.p.hz * pick.scale / scales[i]) break;
            pick = next;
            if (pick.p.hz >= floor_.target_hz) break;
        }
        if (pick.p.hz < full.p.hz * (1 + worth_a_switch)) pick = full;
    }

    char text[320];
    const bool by_link = link_bound(pick);
    const bool by_round_trip = (rtt_s + pick.p.remote_s + pick.p.transfer_s) / requests_in_flight_ > std::max(pick.p.remote_s, pick.p.transfer_s);
    std::snprintf(text, sizeof text, "%s (%.1f MB/s seen, RTT %.0f ms): %s at scale %.2f, %.1f Hz predicted (remote %.0f ms, transfer %.0f ms a frame)",
                  by_round_trip ? "round-trip-limited" : by_link ? "link-limited" : "remote-limited", link_bytes_per_s() / 1e6, rtt_s * 1000, auto_chains[pick.chain].name, pick.scale,
                  pick.p.hz, pick.p.remote_s * 1000, pick.p.transfer_s * 1000);
    std::string reason = text;
    if (!lossless_color(pick.chain)) {
        const Candidate lossless = [&] {
            Candidate b{0, pick.scale, predict(0, pick.scale, rtt_s)};
            for (std::size_t i = 1; i < auto_chains.size(); ++i)
                if (lossless_color(i))
                    if (const Prediction p = predict(i, pick.scale, rtt_s); p.hz > b.p.hz) b = {i, pick.scale, p};
            return b;
        }();
        std::snprintf(text, sizeof text, "; lossless colour at best %s, %.1f Hz", auto_chains[lossless.chain].name, lossless.p.hz);
        reason += text;
    }
    if (pick.scale < full.scale) {
        std::snprintf(text, sizeof text, "; at full scale %.1f Hz, below the %.0f Hz target", full.p.hz, floor_.target_hz);
        reason += text;
    }
    return {pick.chain, pick.scale, pick.p.hz, reason};
}

std::optional<AutoChoice> CodecPolicy::decide(Clock::time_point now, std::optional<double> rtt_ms) {
    if (content_fraction_ < 0 || frames_since_switch_ < dwell_frames || (switches_ > 0 && now - switched_at_ < dwell)) return std::nullopt;
    const double rtt_s = rtt_ms ? *rtt_ms / 1000 : 0;
    AutoChoice next = choose(rtt_s);
    const Prediction now_gives = predict(current_.chain, current_.scale, rtt_s);
    const bool same = next.chain == current_.chain && std::abs(next.scale - current_.scale) < 1e-9;
    const bool higher_quality = next.scale > current_.scale + 1e-9 || (lossless_color(next.chain) && !lossless_color(current_.chain));
    const bool worth = !allowed(current_.chain) || next.predicted_hz > now_gives.hz * (1 + worth_a_switch) ||
                       (higher_quality && next.predicted_hz >= now_gives.hz * (1 - tie));
    if (same || !worth) {
        current_.predicted_hz = now_gives.hz;
        if (same) {
            current_.reason = next.reason;
        } else {
            char text[200];
            std::snprintf(text, sizeof text, "kept at %.1f Hz predicted: %s at scale %.2f would give %.1f Hz, not worth a switch", now_gives.hz,
                          auto_chains[next.chain].name, next.scale, next.predicted_hz);
            current_.reason = text;
        }
        return std::nullopt;
    }
    current_ = std::move(next);
    switched_at_ = now;
    frames_since_switch_ = 0;
    ++switches_;
    return current_;
}

}  // namespace hrr::gateway
