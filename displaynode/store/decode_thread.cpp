#include "displaynode/store/decode_thread.hpp"

#include <algorithm>
#include <iterator>
#include <map>
#include <new>
#include <tuple>

namespace hrr::displaynode {

DecodeThread::DecodeThread(unsigned threads, std::size_t max_waiting)
    : pool_(threads), max_waiting_(std::max<std::size_t>(max_waiting, 1)), thread_([this] { loop(); }) {}

DecodeThread::~DecodeThread() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    work_.notify_one();
    thread_.join();
}

bool DecodeThread::fold(MarkedFrame&& older, MarkedFrame& newer) {
    // Only the frame right before: a frame lost between them changed what `newer` keeps, and `older` does not have it.
    if (newer.predecessor() != older.number) return false;
    // The same views, so that `newer` starts where `older` started (its predecessor's copy, or background).
    // Their matrices may differ (the head moved): the decoded frame takes `newer`'s, as it would have.
    const auto same_base = [](const protocol::FrameView& x, const protocol::FrameView& y) {
        return x.spec.view_id == y.spec.view_id && x.spec.width == y.spec.width && x.spec.height == y.spec.height &&
               x.spec.depth_convention == y.spec.depth_convention && x.background == y.background && x.tiles_x == y.tiles_x &&
               x.tiles_y == y.tiles_y;
    };
    const auto& a = older.begin.views;
    const auto& b = newer.begin.views;
    if (!std::equal(a.begin(), a.end(), b.begin(), b.end(), same_base)) return false;
    using Position = std::tuple<std::uint16_t, protocol::Layer, std::uint16_t, std::uint16_t>;
    const auto position = [](const protocol::Tile& t) { return Position{t.view_id, t.layer, t.x, t.y}; };
    const auto overlap = [](const protocol::Tile& p, const protocol::Tile& q) {
        return p.view_id == q.view_id && p.layer == q.layer && p.x < q.x + q.w && q.x < p.x + p.w && p.y < q.y + q.h && q.y < p.y + p.h;
    };
    // Decided before anything changes: tiles of one grid (another tile size cannot fold), and room for the result.
    std::map<Position, std::size_t> newer_at;  // indexes, not pointers: newer.tiles grows below
    for (std::size_t i = 0; i < newer.tiles.size(); ++i) newer_at[position(newer.tiles[i])] = i;
    std::vector<protocol::Tile*> only_older;
    for (protocol::Tile& t : older.tiles) {
        const auto it = newer_at.find(position(t));
        if (it == newer_at.end()) {
            if (std::any_of(newer.tiles.begin(), newer.tiles.end(), [&](const protocol::Tile& n) { return overlap(t, n); })) return false;
            only_older.push_back(&t);
        } else if (newer.tiles[it->second].w != t.w || newer.tiles[it->second].h != t.h) {
            return false;
        }
    }
    newer.tiles.reserve(newer.tiles.size() + only_older.size());  // may throw: nothing has changed yet
    for (protocol::Tile& t : older.tiles) {
        const auto it = newer_at.find(position(t));
        if (it == newer_at.end()) continue;
        // "As in the older frame": its tile, whatever it was (an UNCHANGED one now means as in its predecessor).
        protocol::Tile& kept = newer.tiles[it->second];
        if (kept.tile_flags & protocol::tile_flag::unchanged) kept = std::move(t);
    }
    // Where the newer frame has no tile, its pixels were the older one's.
    for (protocol::Tile* t : only_older) newer.tiles.push_back(std::move(*t));
    // Where neither has a tile, and where both said UNCHANGED, the pixels are the older frame's predecessor's.
    newer.keeps_from = older.predecessor();
    return true;
}

void DecodeThread::submit(MarkedFrame frame) {
    {
        std::lock_guard lock(mutex_);
        if (waiting_.size() >= max_waiting_) {
            MarkedFrame oldest = std::move(waiting_.front());
            waiting_.pop_front();
            MarkedFrame& next = waiting_.empty() ? frame : waiting_.front();
            bool folded = false;
            try {
                folded = fold(std::move(oldest), next);
            } catch (const std::bad_alloc&) {  // no room for the folded frame: the older one is lost, the newer as it was
            }
            if (folded) ++dropped_.folded;
            else ++dropped_.lost;
        }
        waiting_.push_back(std::move(frame));
    }
    work_.notify_one();
}

std::vector<DecodeThread::Result> DecodeThread::take_done() {
    std::lock_guard lock(mutex_);
    return std::exchange(done_, {});
}

DecodeThread::Dropped DecodeThread::take_dropped() {
    std::lock_guard lock(mutex_);
    return std::exchange(dropped_, {});
}

void DecodeThread::wait_until_idle() {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [&] { return stopping_ || (waiting_.empty() && !decoding_); });
}

FrameStoreHeld DecodeThread::held() {
    std::lock_guard lock(mutex_);
    FrameStoreHeld h;
    for (const MarkedFrame& f : waiting_) {
        ++h.frames;
        for (const protocol::Tile& t : f.tiles) h.bytes += t.data.size();
    }
    if (decoding_) {
        ++h.frames;
        h.bytes += decoding_bytes_;
    }
    for (const Result& r : done_) {
        if (!r.frame) continue;
        ++h.frames;
        for (const DecodedView& v : r.frame->views) h.bytes += v.color.size() * sizeof(Rgba8) + v.depth.size() * sizeof(float);
    }
    return h;
}

void DecodeThread::hold(bool held) {
    {
        std::lock_guard lock(mutex_);
        held_ = held;
    }
    work_.notify_one();
}

void DecodeThread::loop() {
    std::unique_lock lock(mutex_);
    while (true) {
        work_.wait(lock, [&] { return stopping_ || (!held_ && !waiting_.empty()); });
        if (stopping_) break;
        MarkedFrame frame = std::move(waiting_.front());
        waiting_.pop_front();
        decoding_ = true;
        decoding_bytes_ = 0;
        for (const protocol::Tile& t : frame.tiles) decoding_bytes_ += t.data.size();
        lock.unlock();
        Result result{frame.number, nullptr, {}};
        try {
            auto decoded = std::make_shared<DecodedFrame>();
            if (auto error = decode_frame(frame, last_.get(), pool_, *decoded)) result.error = std::move(*error);
            else result.frame = last_ = std::move(decoded);
        } catch (const std::exception& e) {  // out of memory for a frame's images: that frame is lost, not the node
            result.error = e.what();
        } catch (...) {
            result.error = "decoding failed";
        }
        lock.lock();
        decoding_ = false;
        // Bounded too: results nobody takes (a loop that stopped) do not pile up images.
        if (done_.size() > max_waiting_ + 1) {
            done_.erase(done_.begin());
            ++dropped_.lost;
        }
        done_.push_back(std::move(result));
        if (waiting_.empty()) idle_.notify_all();
    }
    idle_.notify_all();
}

}  // namespace hrr::displaynode
