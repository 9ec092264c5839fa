#include "tools/relay/link_shaping.hpp"

#include <algorithm>
#include <cmath>

namespace hrr::relay {

namespace {
constexpr double burst_bytes = 64 * 1024;  // what the bucket holds: a chunk may leave whole
}

void ShapedDirection::push(std::span<const std::uint8_t> bytes, Clock::time_point now) {
    if (bytes.empty()) return;
    chunks_.push_back({now + shaping_.delay, std::vector<std::uint8_t>(bytes.begin(), bytes.end()), 0});
    buffered_ += bytes.size();
}

void ShapedDirection::refill(Clock::time_point now) const {
    if (shaping_.bytes_per_second <= 0) return;
    if (refilled_) tokens_ = std::min(burst_bytes, tokens_ + std::chrono::duration<double>(now - *refilled_).count() * shaping_.bytes_per_second);
    else tokens_ = burst_bytes;
    refilled_ = now;
}

std::optional<Clock::time_point> ShapedDirection::next_due(Clock::time_point now) const {
    if (chunks_.empty()) return std::nullopt;
    const Clock::time_point due = chunks_.front().due;
    if (shaping_.bytes_per_second <= 0) return due;
    refill(now);
    if (tokens_ >= 1) return due;
    // Until the bucket holds a byte again.
    const auto wait = std::chrono::duration<double>((1 - tokens_) / shaping_.bytes_per_second);
    return std::max(due, now + std::chrono::duration_cast<Clock::duration>(wait) + std::chrono::microseconds(1));
}

std::vector<std::uint8_t> ShapedDirection::take(Clock::time_point now, std::size_t most) {
    std::vector<std::uint8_t> out;
    if (shaping_.bytes_per_second > 0) {
        refill(now);
        most = std::min(most, std::size_t(std::max(0.0, std::floor(tokens_))));
    }
    while (!chunks_.empty() && chunks_.front().due <= now && out.size() < most) {
        Chunk& c = chunks_.front();
        const std::size_t n = std::min(most - out.size(), c.bytes.size() - c.sent);
        out.insert(out.end(), c.bytes.begin() + std::ptrdiff_t(c.sent), c.bytes.begin() + std::ptrdiff_t(c.sent + n));
        c.sent += n;
        if (c.sent == c.bytes.size()) chunks_.pop_front();
    }
    buffered_ -= out.size();
    if (shaping_.bytes_per_second > 0) tokens_ -= double(out.size());
    return out;
}

}  // namespace hrr::relay
