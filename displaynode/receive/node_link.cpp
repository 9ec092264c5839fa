#include "displaynode/receive/node_link.hpp"

namespace hrr::displaynode {

bool InProcessNodeLink::deliver(protocol::cluster::ClusterMessage message) {
    if (inbox_.size() >= capacity_) return false;
    inbox_.emplace_back(std::move(message));
    return true;
}

// Nothing waits here: the tests' clock is their own, and a message is either queued or not.
Received InProcessNodeLink::receive(std::chrono::milliseconds) {
    if (inbox_.empty()) return NoMessage{};
    Received next = std::move(inbox_.front());
    inbox_.pop_front();
    return next;
}

void InProcessNodeLink::report(const protocol::cluster::NodeStats& stats) {
    if (reports_.size() >= capacity_) reports_.pop_front();
    reports_.push_back(stats);
}

void InProcessNodeLink::swapped(const protocol::cluster::Swapped& swap) {
    if (swaps_.size() >= capacity_) swaps_.pop_front();
    swaps_.push_back(swap);
}

bool InProcessNodeLink::wants_images(std::chrono::steady_clock::time_point now) const {
    return !finished_ && (!last_images_ || now - *last_images_ >= image_interval_);
}

void InProcessNodeLink::offer_images(std::vector<ScreenShot> shots, std::chrono::steady_clock::time_point now) {
    if (!wants_images(now)) return;
    last_images_ = now;
    if (image_rounds_.size() >= capacity_) image_rounds_.pop_front();
    image_rounds_.push_back(std::move(shots));
}

}  // namespace hrr::displaynode
