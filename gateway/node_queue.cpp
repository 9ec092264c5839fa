#include "gateway/node_queue.hpp"

#include <algorithm>

namespace hrr::gateway {

std::deque<NodeQueue::Frame>::iterator NodeQueue::drop(std::deque<Frame>::iterator frame) {
    for (const Outgoing& m : frame->messages) bytes_ -= m->size();
    return frames_.erase(frame);
}

namespace {
bool holds_unchanged_tile(const std::deque<Outgoing>& messages) {
    return std::any_of(messages.begin(), messages.end(),
                       [](const Outgoing& m) { return m->tile && (m->tile->tile_flags & protocol::tile_flag::unchanged); });
}
}  // namespace

std::size_t NodeQueue::begin_frame(std::uint64_t frame) {
    if (!frames_.empty() && !frames_.back().complete) abandon_frame();
    std::size_t dropped = 0;
    while (true) {
        if (frames_unsent() < capacity_) break;
        // Frames go out in order, so every frame after an unsent one is unsent too.
        auto it = std::find_if(frames_.begin(), frames_.end(), [](const Frame& f) { return !f.started; });
        do {
            it = drop(it);
            ++dropped;
        } while (it != frames_.end() && holds_unchanged_tile(it->messages));
    }
    dropped_ += dropped;
    frames_.push_back(Frame{frame, {}, false, false});
    return dropped;
}

std::size_t NodeQueue::frames_unsent() const {
    return std::size_t(std::count_if(frames_.begin(), frames_.end(), [](const Frame& f) { return !f.started; }));
}

void NodeQueue::push(Outgoing message) {
    if (frames_.empty() || frames_.back().complete) return;  // no open frame: a caller's bug, and nothing to attach it to
    bytes_ += message->size();
    frames_.back().messages.push_back(std::move(message));
}

void NodeQueue::end_frame() {
    if (!frames_.empty()) frames_.back().complete = true;
}

void NodeQueue::abandon_frame() {
    if (frames_.empty() || frames_.back().complete) return;
    if (frames_.back().started) {
        // Part of it is on its way: the node sees no mark for it and discards it; the rest stays here.
        for (const Outgoing& m : frames_.back().messages) bytes_ -= m->size();
        frames_.back().messages.clear();
        frames_.back().complete = true;
    } else {
        drop(std::prev(frames_.end()));
    }
}

std::optional<Outgoing> NodeQueue::pop() {
    while (!frames_.empty()) {
        Frame& f = frames_.front();
        if (!f.messages.empty()) {
            Outgoing m = std::move(f.messages.front());
            f.messages.pop_front();
            f.started = true;
            bytes_ -= m->size();
            return m;
        }
        if (!f.complete) return std::nullopt;  // still being filled
        frames_.pop_front();
    }
    return std::nullopt;
}

}  // namespace hrr::gateway
