#include "displaynode/decode_thread.hpp"

#include <algorithm>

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

void DecodeThread::submit(MarkedFrame frame) {
    {
        std::lock_guard lock(mutex_);
        if (waiting_.size() >= max_waiting_) {
            waiting_.pop_front();
            ++dropped_;
        }
        waiting_.push_back(std::move(frame));
    }
    work_.notify_one();
}

std::vector<DecodeThread::Result> DecodeThread::take_done() {
    std::lock_guard lock(mutex_);
    return std::exchange(done_, {});
}

std::uint64_t DecodeThread::take_dropped() {
    std::lock_guard lock(mutex_);
    return std::exchange(dropped_, 0);
}

void DecodeThread::wait_until_idle() {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [&] { return waiting_.empty() && !decoding_; });
}

void DecodeThread::loop() {
    std::unique_lock lock(mutex_);
    while (true) {
        work_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
        if (stopping_) return;
        MarkedFrame frame = std::move(waiting_.front());
        waiting_.pop_front();
        decoding_ = true;
        lock.unlock();
        Result result{frame.number, nullptr, {}};
        auto decoded = std::make_shared<DecodedFrame>();
        try {
            if (auto error = FrameStore::decode(frame, last_.get(), pool_, *decoded)) result.error = std::move(*error);
            else result.frame = last_ = std::move(decoded);
        } catch (const std::exception& e) {  // out of memory for a frame's images: that frame is lost, not the node
            result.error = e.what();
        }
        lock.lock();
        decoding_ = false;
        // Bounded too: results nobody takes (a loop that stopped) do not pile up images.
        if (done_.size() > max_waiting_ + 1) {
            done_.erase(done_.begin());
            ++dropped_;
        }
        done_.push_back(std::move(result));
        if (waiting_.empty()) idle_.notify_all();
    }
}

}  // namespace hrr::displaynode
