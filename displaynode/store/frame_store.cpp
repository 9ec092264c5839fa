#include "displaynode/store/frame_store.hpp"

#include <algorithm>
#include <cstring>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/frame_decoder.hpp"

namespace hrr::displaynode {

using namespace protocol;
namespace cluster = protocol::cluster;


FrameStore::FrameStore(ThreadPool& pool, std::size_t capacity) : pool_(pool), capacity_(std::max<std::size_t>(capacity, 1)) {}

void FrameStore::on_views(const cluster::FrameViews& views) {
    if (open_) {  // never marked: the link cut it off (its number may come again now)
        ++counters_.discarded;
        ++counters_.frames_lost;
    }
    open_.reset();
    // Bounded before anything is allocated: a frame's pixels, and its tiles (two layers a grid cell).
    std::uint64_t pixels = 0, tiles = 0;
    for (const FrameView& v : views.begin.views) {
        pixels += std::uint64_t{v.spec.width} * v.spec.height;
        tiles += 2ull * v.tiles_x * v.tiles_y;
    }
    if (pixels > max_frame_pixels) {
        ++counters_.refused;
        ++counters_.frames_lost;
        return;
    }
    // The frames between a frame and the one it keeps went to no node: what they changed came as content.
    const auto keeps_from = views.keeps_from != 0 ? std::optional<std::uint64_t>(views.keeps_from) : std::nullopt;
    open_ = Assembling{MarkedFrame{views.frame, views.begin, views.screen_views, {}, keeps_from}, tiles};
}

void FrameStore::on_tile(cluster::FrameTile&& tile) {
    if (!open_ || tile.frame != open_->frame.number || open_->frame.tiles.size() >= open_->max_tiles) {
        ++counters_.refused;
        return;
    }
    open_->frame.tiles.push_back(std::move(tile.tile));
}

std::optional<std::uint64_t> FrameStore::on_mark(const cluster::FrameMark& mark, std::string* why) {
    auto marked = take_marked(mark, why);
    if (!marked) return std::nullopt;
    auto frame = std::make_shared<DecodedFrame>();
    const auto before = complete_.find(marked->predecessor());
    if (auto error = decode_frame(*marked, before == complete_.end() ? nullptr : before->second.get(), pool_, *frame)) {
        count_lost();
        if (why) *why = "frame " + std::to_string(marked->number) + ": " + *error;
        return std::nullopt;
    }
    add_decoded(std::move(frame));
    return marked->number;
}

std::optional<MarkedFrame> FrameStore::take_marked(const cluster::FrameMark& mark, std::string* why) {
    auto fail = [&](std::string text, std::uint64_t* counter, bool frame_lost) -> std::optional<MarkedFrame> {
        ++*counter;
        counters_.frames_lost += frame_lost;
        if (why) *why = std::move(text);
        return std::nullopt;
    };
    if (!open_ || mark.frame != open_->frame.number)
        return fail("a mark for frame " + std::to_string(mark.frame) + ", which is not open", &counters_.refused, false);
    MarkedFrame marked = std::move(open_->frame);
    open_.reset();
    if (marked.tiles.size() != mark.tiles)
        return fail("frame " + std::to_string(marked.number) + ": " + std::to_string(marked.tiles.size()) + " tiles came of " +
                        std::to_string(mark.tiles),
                    &counters_.discarded, true);
    return marked;
}

void FrameStore::add_decoded(std::shared_ptr<const DecodedFrame> frame) {
    const std::uint64_t number = frame->number;
    complete_[number] = std::move(frame);
    ++counters_.complete;
    evict();
}

void FrameStore::count_lost(std::uint64_t frames) {
    counters_.refused += frames;
    counters_.frames_lost += frames;
}

void FrameStore::pin(std::uint64_t number) {
    if (!complete_.count(number)) return;  // only a frame it has can be on the screens
    pinned_ = number;
    evict();
}

void FrameStore::evict() {
    if (complete_.empty()) return;
    const std::uint64_t newest = complete_.rbegin()->first;
    auto kept = [&](std::uint64_t n) { return n == newest || (pinned_ && n == *pinned_); };
    // Older than the frame on the screens: of no use (but as the newest).
    for (auto it = complete_.begin(); it != complete_.end();)
        it = !kept(it->first) && pinned_ && it->first < *pinned_ ? complete_.erase(it) : std::next(it);
    // Then the oldest, down to `capacity` besides the one on the screens.
    std::size_t others = complete_.size() - (pinned_ && complete_.count(*pinned_) ? 1 : 0);
    for (auto it = complete_.begin(); others > capacity_ && it != complete_.end();) {
        if (kept(it->first)) {
            ++it;
            continue;
        }
        it = complete_.erase(it);
        --others;
    }
}

std::shared_ptr<const DecodedFrame> FrameStore::frame(std::uint64_t number) const {
    const auto it = complete_.find(number);
    return it == complete_.end() ? nullptr : it->second;
}

FrameStoreHeld FrameStore::held() const {
    FrameStoreHeld held;
    for (const auto& [number, frame] : complete_) {
        ++held.frames;
        for (const DecodedView& v : frame->views) held.bytes += v.color.size() * sizeof(Rgba8) + v.depth.size() * sizeof(float);
    }
    if (open_) {
        ++held.frames;
        for (const protocol::Tile& t : open_->frame.tiles) held.bytes += t.data.size();
    }
    return held;
}

std::vector<std::uint64_t> FrameStore::complete_numbers() const {
    std::vector<std::uint64_t> numbers;
    for (const auto& [number, frame] : complete_) numbers.push_back(number);
    return numbers;
}

std::optional<std::uint64_t> FrameStore::newest_complete() const {
    if (complete_.empty()) return std::nullopt;
    return complete_.rbegin()->first;
}

}  // namespace hrr::displaynode
