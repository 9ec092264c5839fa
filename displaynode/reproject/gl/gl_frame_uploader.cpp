#include "displaynode/reproject/gl/gl_frame_uploader.hpp"

#include <algorithm>
#include <exception>

namespace hrr::displaynode::gl {

namespace {

constexpr std::size_t kept_uploaded = 2;  // the newest frames uploaded: the agreement may name the one before the newest
constexpr std::size_t kept_free = 1;

}  // namespace

bool same_frame(const std::weak_ptr<const DecodedFrame>& a, const std::shared_ptr<const DecodedFrame>& b) {
    // By owner: a weak_ptr keeps its control block, so a new frame at the old one's address is still another.
    return b && !a.owner_before(b) && !b.owner_before(a);
}

bool PreparedFrame::is(const std::shared_ptr<const DecodedFrame>& other) const { return same_frame(frame, other); }

std::size_t PreparedFrame::layer(std::size_t index) {
    if (!layer_of[index]) layer_of[index] = layers_given++;
    return *layer_of[index];
}

GlFrameUploader::GlFrameUploader(const HeadlessGl& drawing) : context_(drawing.share()), thread_([this] { run(); }) {}

GlFrameUploader::~GlFrameUploader() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
    // What was given back after the thread ended: deleted in the caller's context.
    uploaded_.clear();
    free_.clear();
}

void GlFrameUploader::prepare(std::shared_ptr<const DecodedFrame> frame, std::vector<std::size_t> views, std::size_t room_for) {
    if (!frame) return;
    std::erase_if(views, [&](std::size_t i) { return i >= frame->views.size(); });
    if (views.empty()) return;
    {
        std::lock_guard lock(mutex_);
        if (failure_) return;
        if (pending_) ++counters_.replaced;
        pending_ = Job{std::move(frame), std::move(views), room_for};
    }
    wake_.notify_one();
}

std::unique_ptr<PreparedFrame> GlFrameUploader::take(const std::shared_ptr<const DecodedFrame>& frame) {
    if (!frame) return nullptr;
    std::unique_lock lock(mutex_);
    if (pending_ && pending_->frame == frame) {
        pending_.reset();  // the caller uploads it now: not twice
        idle_.notify_all();
    }
    // Under way: done sooner than the caller could do it again (bounded: a GPU that hangs for a second is
    // not waited for).
    if (busy_ && same_frame(in_progress_, frame)) idle_.wait_for(lock, std::chrono::seconds(1), [&] { return !busy_; });
    std::unique_ptr<PreparedFrame> found;
    std::vector<std::unique_ptr<PreparedFrame>> unused;
    // The agreement never goes back: frames uploaded before this one will not be drawn, and their layers are free.
    for (auto it = uploaded_.begin(); it != uploaded_.end();) {
        const auto held = (*it)->frame.lock();
        if ((*it)->is(frame)) {
            found = std::move(*it);
            ++counters_.taken;
        } else if (!held || held->number < frame->number) {
            if (free_.size() < kept_free) free_.push_back(std::move(*it));
            else unused.push_back(std::move(*it));
        } else {
            ++it;
            continue;
        }
        it = uploaded_.erase(it);
    }
    lock.unlock();
    unused.clear();  // deleted in the caller's context, outside the lock
    return found;
}

std::unique_ptr<PreparedFrame> GlFrameUploader::take_free() {
    std::lock_guard lock(mutex_);
    if (free_.empty()) return nullptr;
    auto set = std::move(free_.back());
    free_.pop_back();
    return set;
}

void GlFrameUploader::give_back(std::unique_ptr<PreparedFrame> done) {
    if (!done || !done->layers) return;
    done->layers->hand_over();  // the uploader writes into it only once this context's draws from it are done
    std::unique_lock lock(mutex_);
    if (free_.size() < kept_free) free_.push_back(std::move(done));
    lock.unlock();
}

UploaderCounters GlFrameUploader::counters() const {
    std::lock_guard lock(mutex_);
    return counters_;
}

std::optional<std::string> GlFrameUploader::failure() const {
    std::lock_guard lock(mutex_);
    return failure_;
}

bool GlFrameUploader::wait_idle(std::chrono::milliseconds limit) const {
    std::unique_lock lock(mutex_);
    return idle_.wait_for(lock, limit, [&] { return !pending_ && !busy_; });
}

void GlFrameUploader::run() {
    try {
        context_->make_current();
        StagingRing staging;
        for (;;) {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stopping_ || pending_; });
            if (stopping_) break;
            Job job = std::move(*pending_);
            pending_.reset();
            busy_ = true;
            in_progress_ = job.frame;
            std::unique_ptr<PreparedFrame> set;
            if (!free_.empty()) {
                set = std::move(free_.back());
                free_.pop_back();
            } else if (uploaded_.size() >= kept_uploaded) {
                set = std::move(uploaded_.front());
                uploaded_.pop_front();
            }
            lock.unlock();
            bool ok = true;
            try {
                if (!set) set = std::make_unique<PreparedFrame>();
                if (!set->layers) set->layers = std::make_unique<GlViewLayers>();
                set->layers->take_over();
                set->frame = job.frame;
                set->layer_of.assign(job.frame->views.size(), std::nullopt);
                set->layers_given = 0;
                std::vector<GlViewLayers::LayerUpload> uploads;
                for (const std::size_t i : job.views) uploads.push_back({set->layer(i), &job.frame->views[i]});
                // Sized for all of them and the room asked for at once: one upload, the arrays made once.
                set->layers->forget(std::max(uploads.size(), job.room_for));
                set->layers->upload(uploads, staging);
                set->layers->hand_over();
            } catch (const std::exception&) {
                ok = false;  // the drawing thread uploads this frame itself, and meets the error there
                if (set && set->layers) set->layers->forget();
            }
            job.frame.reset();  // its images go with the store, not with this thread
            lock.lock();
            if (ok) {
                ++counters_.uploaded;
                uploaded_.push_back(std::move(set));
                while (uploaded_.size() > kept_uploaded) {  // the oldest, where the drawing thread took no other meanwhile
                    if (free_.size() < kept_free) free_.push_back(std::move(uploaded_.front()));
                    uploaded_.pop_front();
                }
            } else {
                ++counters_.failed;
                if (set && free_.size() < kept_free) free_.push_back(std::move(set));
            }
            set.reset();  // deleted here, with this thread's context current, where not kept
            busy_ = false;
            in_progress_.reset();
            idle_.notify_all();
        }
        std::lock_guard lock(mutex_);
        uploaded_.clear();
        free_.clear();
    } catch (const std::exception& e) {
        // The context would not be current, or a buffer could not be made: uploads ahead end here.
        std::lock_guard lock(mutex_);
        failure_ = e.what();
        pending_.reset();
        busy_ = false;
        in_progress_.reset();
        idle_.notify_all();
    }
    context_->release();
}

}  // namespace hrr::displaynode::gl
