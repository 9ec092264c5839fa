// codecs.auto against a simulated remote and link: a world with a known bandwidth, round trip,
// render cost and, per chain, true sizes and encoding costs (deliberately not the policy's priors).
// Each frame the world produces what the gateway would see of it under the chain and scale in
// force; the policy's choices are applied as the gateway applies them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <random>

#include "gateway/codec_policy.hpp"

using namespace hrr::gateway;
using Clock = CodecPolicy::Clock;

namespace {

std::size_t chain_named(const char* name) {
    for (std::size_t i = 0; i < auto_chains.size(); ++i)
        if (std::strcmp(auto_chains[i].name, name) == 0) return i;
    throw std::runtime_error(name);
}

struct World {
    double bytes_per_s = 10e6;
    double rtt_ms = 200;
    double render_ms_per_mpix = 40;
    double content = 0.6;  // fraction of pixels carried (the rest background or unchanged)
    std::uint64_t full_pixels = 4 * 480 * 480;
    // Per chain (auto_chains' order): depth and colour coded / raw, encode ms per carried MPix.
    std::array<double, 5> depth_ratio{1.0, 0.15, 0.11, 0.15, 0.11};
    std::array<double, 5> color_ratio{1.0, 0.20, 0.12, 0.05, 0.05};
    std::array<double, 5> encode_ms{1.0, 4, 9, 8, 12};
    double noise = 0;  // relative, on every figure
    std::mt19937 random{7};

    double jitter() { return noise == 0 ? 1 : std::uniform_real_distribution<double>(1 - noise, 1 + noise)(random); }

    // What the gateway sees of one frame, and how long the frame took (the time to the next one).
    std::pair<FrameObservation, double> frame(std::size_t chain, double scale, bool streamed_as_encoded = true) {
        FrameObservation f;
        f.chain = chain;
        f.scale = scale;
        f.whole_pixels = std::uint64_t(double(full_pixels) * scale * scale);
        f.content_pixels = std::uint64_t(double(f.whole_pixels) * content);
        f.depth_coded = std::uint64_t(double(f.content_pixels) * 4 * depth_ratio[chain] * jitter());
        f.color_coded = std::uint64_t(double(f.content_pixels) * 4 * color_ratio[chain] * jitter());
        f.wire_bytes = f.depth_coded + f.color_coded + 2000;
        f.render_ms = render_ms_per_mpix * double(f.whole_pixels) / 1e6 * jitter();
        f.encode_ms = encode_ms[chain] * double(f.content_pixels) / 1e6 * jitter();
        const double transfer = double(f.wire_bytes) / bytes_per_s;
        // The remote sends tiles as it codes them: the arrivals take the longer of the two.
        f.span_s = streamed_as_encoded ? std::max(transfer, f.encode_ms / 1000) : transfer;
        const double remote = (f.render_ms + f.encode_ms) / 1000;
        return {f, std::max({remote, transfer, (rtt_ms / 1000 + remote + transfer) / 2})};
    }
};

struct Outcome {
    std::size_t chain;
    double scale;
    std::uint64_t switches;
    double last_period_s;
};

Outcome run(World& world, CodecPolicy::Floor floor, std::size_t start, int frames) {
    CodecPolicy policy(floor, 2, start, 1.0);
    std::size_t chain = start;
    double scale = 1.0;
    auto now = Clock::time_point{} + std::chrono::hours(1);
    double period = 0;
    for (int i = 0; i < frames; ++i) {
        auto [f, took] = world.frame(chain, scale);
        period = took;
        now += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(took));
        policy.observe(f, now);
        if (const auto choice = policy.decide(now, world.rtt_ms)) {
            chain = choice->chain;
            scale = choice->scale;
            EXPECT_FALSE(choice->reason.empty());
        }
    }
    return {chain, scale, policy.switches(), period};
}

// The frame rate each fixed chain gives in this world at full scale.
double fixed_hz(World world, std::size_t chain) { return 1 / world.frame(chain, 1.0).second; }

}  // namespace

TEST(CodecPolicy, ASlowLinkGetsAChainAboutAsFastAsTheBestFixedOne) {
    World world;  // 10 MB/s, as the seeds' Supercomputing demo, with a shorter round trip
    world.rtt_ms = 60;
    const Outcome r = run(world, {}, chain_named("raw/raw"), 200);
    EXPECT_STRNE(auto_chains[r.chain].name, "raw/raw");
    EXPECT_EQ(r.scale, 1.0) << "the target rate is reached at full scale: no pixels traded";
    double best_fixed = 0;
    for (std::size_t c = 0; c < auto_chains.size(); ++c) best_fixed = std::max(best_fixed, fixed_hz(world, c));
    EXPECT_GE(best_fixed, 10.0);
    // Within 10 %: the sizes of chains it has not tried come from the priors, and lossless colour
    // wins over JPEG when the two are predicted within 5 % of each other.
    EXPECT_GE(1 / r.last_period_s, 0.9 * best_fixed) << "at " << auto_chains[r.chain].name;
    EXPECT_GT(1 / r.last_period_s, 4 * fixed_hz(world, chain_named("raw/raw")));
    EXPECT_LE(r.switches, 3u);
}

TEST(CodecPolicy, AFastLinkGetsTheChainThatCodesFastest) {
    World world;
    world.bytes_per_s = 1e9;
    world.rtt_ms = 0.2;
    world.encode_ms = {0.5, 30, 80, 70, 110};  // a remote with few cores for coding: coding sets the pace
    const Outcome r = run(world, {}, chain_named("Quant+Zstd/JPEG"), 200);
    EXPECT_STREQ(auto_chains[r.chain].name, "raw/raw");
    EXPECT_EQ(r.scale, 1.0);
}

TEST(CodecPolicy, PixelsAreTradedOnlyBelowTheTargetRateAndNeverBelowTheFloor) {
    World world;
    world.bytes_per_s = 0.5e6;  // even the smallest chain waits for the link: about 1.4 Hz at full scale
    const Outcome r = run(world, {0.6, 10, true, true}, chain_named("Quant+LZ4/LZ4"), 300);
    EXPECT_STREQ(auto_chains[r.chain].name, "Quant+Zstd/JPEG");
    EXPECT_NEAR(r.scale, 0.6, 1e-9) << "the target is out of reach: down to the floor, no further";
    EXPECT_GT(1 / r.last_period_s, 2.0 * fixed_hz(world, chain_named("Quant+Zstd/JPEG")));

    World fast;
    fast.bytes_per_s = 5e6;
    const Outcome reached = run(fast, {0.3, 5, true, true}, chain_named("raw/raw"), 300);
    EXPECT_GE(1 / reached.last_period_s, 5.0 * 0.95);
    EXPECT_GT(reached.scale, 0.3 + 1e-9) << "the largest scale that reaches the target, not the smallest allowed";
}

TEST(CodecPolicy, LosslessColourFloorNeverPicksJpeg) {
    World world;
    world.rtt_ms = 60;
    CodecPolicy::Floor floor;
    floor.lossy_color = false;
    const Outcome r = run(world, floor, chain_named("raw/raw"), 200);
    EXPECT_TRUE(auto_chains[r.chain].color != hrr::config::ColorCodec::jpeg) << auto_chains[r.chain].name;
    EXPECT_STREQ(auto_chains[r.chain].name, "Quant+Zstd/Zstd");
}

TEST(CodecPolicy, ALinkSeenOnlyWaitingForTheRemoteIsNotTakenForTheLimit) {
    // Every arrival paced by the remote's coding: the rate seen is a lower bound of the link's,
    // and taking it for the link would make every chain that sends more look slow.
    World world;
    world.bytes_per_s = 1e9;
    world.rtt_ms = 0.2;
    world.encode_ms = {0.5, 30, 80, 70, 110};
    CodecPolicy policy({}, 2, chain_named("Quant+Zstd/JPEG"), 1.0);
    auto now = Clock::time_point{} + std::chrono::hours(1);
    for (int i = 0; i < 6; ++i) {
        auto [f, took] = world.frame(chain_named("Quant+Zstd/JPEG"), 1.0);
        now += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(took));
        policy.observe(f, now);
    }
    EXPECT_EQ(policy.link_bytes_per_s(), 0) << "not seen at its limit";
    EXPECT_EQ(policy.predict(chain_named("raw/raw"), 1.0, 0).transfer_s, 0);
    const auto choice = policy.decide(now, world.rtt_ms);
    ASSERT_TRUE(choice);
    EXPECT_STREQ(auto_chains[choice->chain].name, "raw/raw");
    EXPECT_NE(choice->reason.find("remote-limited"), std::string::npos) << choice->reason;
}

TEST(CodecPolicy, NoisyFiguresDoNotMakeItFlap) {
    World world;
    world.noise = 0.08;
    // Two chains within a few per cent of each other: the choice must settle, not alternate.
    world.bytes_per_s = 1e9;
    world.rtt_ms = 1;
    world.encode_ms = {20, 21, 60, 60, 80};
    const Outcome r = run(world, {}, chain_named("Quant+Zstd/Zstd"), 600);
    EXPECT_LE(r.switches, 3u);
}

TEST(CodecPolicy, WaitsForFramesBeforeItJudges) {
    CodecPolicy policy({}, 2, 0, 1.0);
    World world;
    auto now = Clock::time_point{} + std::chrono::hours(1);
    for (int i = 0; i < 3; ++i) {
        policy.observe(world.frame(0, 1.0).first, now);
        EXPECT_FALSE(policy.decide(now, 200));
    }
    EXPECT_EQ(policy.current().chain, 0u);
    EXPECT_NE(policy.current().reason.find("configured"), std::string::npos);
}

TEST(CodecPolicy, MixedFramesTeachNothingAboutAChain) {
    // A frame with no chain (begun before a switch) still counts for the link, never for sizes.
    CodecPolicy policy({}, 2, 0, 1.0);
    World world;
    auto now = Clock::time_point{} + std::chrono::hours(1);
    auto [f, took] = world.frame(0, 1.0);
    f.chain.reset();
    f.depth_coded = f.color_coded = 1;  // nonsense sizes that must not be learnt
    policy.observe(f, now);
    const double raw_carried = double(world.full_pixels) * world.content * 4 * 2;  // raw/raw: 4 bytes a pixel in each layer
    EXPECT_NEAR(policy.predict(0, 1.0, 0).bytes, raw_carried, raw_carried * 0.01) << "only the carried fraction is learnt";
    EXPECT_GT(policy.link_bytes_per_s(), 0);
}

TEST(CodecPolicy, ChainsMapToConfigKeysAndBack) {
    for (std::size_t i = 0; i < auto_chains.size(); ++i) {
        const auto codecs = with_chain(hrr::config::CodecConfig{}, auto_chains[i]);
        ASSERT_EQ(chain_of(codecs), i) << auto_chains[i].name;
        EXPECT_EQ(codecs.tile_size, 256) << "the chain's keys only";
    }
    hrr::config::CodecConfig zfp;
    zfp.depth = hrr::config::DepthCodec::zfp;
    EXPECT_FALSE(chain_of(zfp));
}

TEST(CodecPolicy, TimesOffTheWireThatAreNotNumbersCountAsNothing) {
    CodecPolicy policy({}, 2, 0, 1.0);
    World world;
    auto now = Clock::time_point{} + std::chrono::hours(1);
    for (int i = 0; i < 6; ++i) {
        auto [f, took] = world.frame(0, 1.0);
        f.render_ms = i % 2 ? std::numeric_limits<double>::quiet_NaN() : -5;
        f.encode_ms = i % 3 ? std::numeric_limits<double>::infinity() : 1e30;
        now += std::chrono::seconds(1);
        policy.observe(f, now);
    }
    for (std::size_t c = 0; c < auto_chains.size(); ++c) {
        const auto p = policy.predict(c, 1.0, 0.01);
        EXPECT_TRUE(std::isfinite(p.hz) && p.hz > 0) << auto_chains[c].name;
        EXPECT_TRUE(std::isfinite(p.remote_s)) << auto_chains[c].name;
    }
    const auto choice = policy.decide(now, 10);
    if (choice) {
        EXPECT_TRUE(std::isfinite(choice->predicted_hz));
    }
}

TEST(CodecPolicy, ARoundTripThatSetsThePaceKeepsTheScale) {
    World world;  // 10 MB/s, 200 ms: two requests in flight cap the rate near 10 Hz, pixels or not
    const Outcome r = run(world, {}, chain_named("Quant+Zstd/Zstd"), 200);
    EXPECT_EQ(r.scale, 1.0) << "fewer pixels would gain too little";
}
