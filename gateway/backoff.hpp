#pragma once
// How long to wait before dialling the remote again (remote.reconnect_ms):
// `first`, doubling up to `max`, each wait drawn from its upper half
// ("equal jitter") so that many gateways restarted together do not dial in
// step. A successful link resets it. Seeded, so tests are deterministic.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>

namespace hrr::gateway {

class Backoff {
public:
    using ms = std::chrono::milliseconds;
    Backoff(ms first, ms max, std::uint64_t seed = std::random_device{}()) : first_(first), max_(std::max(first, max)), step_(first), random_(seed) {}

    ms next() {
        const auto ceiling = step_;
        step_ = std::min(max_, step_ * 2);
        std::uniform_int_distribution<long long> half(ceiling.count() / 2, ceiling.count());
        return ms(half(random_));
    }
    void reset() { step_ = first_; }

private:
    ms first_, max_, step_;
    std::mt19937_64 random_;
};

}  // namespace hrr::gateway
