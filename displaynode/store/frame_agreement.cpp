#include "displaynode/store/frame_agreement.hpp"

namespace hrr::displaynode {

namespace {
constexpr std::uint64_t window = 64;
}

FrameWindow window_of(std::span<const std::uint64_t> complete) {
    FrameWindow w;
    for (std::uint64_t n : complete)
        if (n > w.top) w.top = n;
    if (w.top == 0) return w;
    for (std::uint64_t n : complete)
        if (n > 0 && w.top - n < window) w.mask |= std::uint64_t{1} << (w.top - n);
    return w;
}

FrameWindow combine(const FrameWindow& a, const FrameWindow& b) {
    // A node with no frame has none in common with anyone.
    if (a.top == 0 || b.top == 0) return {};
    const std::uint64_t top = a.top > b.top ? a.top : b.top;
    auto aligned = [&](const FrameWindow& w) {
        const std::uint64_t shift = top - w.top;
        return shift >= window ? std::uint64_t{0} : w.mask << shift;
    };
    return {top, aligned(a) & aligned(b)};
}

std::optional<std::uint64_t> newest_common(const FrameWindow& all) {
    if (all.top == 0 || all.mask == 0) return std::nullopt;
    for (std::uint64_t i = 0; i < window; ++i)
        if (all.mask & (std::uint64_t{1} << i)) return all.top - i;
    return std::nullopt;
}

}  // namespace hrr::displaynode
