#include "common/concurrency/thread_pool.hpp"

namespace hrr {

ThreadPool::ThreadPool(unsigned threads) {
    if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 1; i < threads; ++i) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    work_ready_.notify_all();
    for (auto& w : workers_) w.join();
}

void ThreadPool::run_indices(Job& job, std::unique_lock<std::mutex>& lock) {
    while (job.next < job.count) {
        const std::size_t i = job.next++;
        lock.unlock();
        try {
            (*job.body)(i);
        } catch (...) {
            lock.lock();
            if (!job.error) job.error = std::current_exception();
            lock.unlock();
        }
        lock.lock();
        if (++job.done == job.count) job_done_.notify_all();
    }
}

void ThreadPool::worker_loop() {
    std::uint64_t seen = 0;
    std::unique_lock lock(mutex_);
    while (true) {
        work_ready_.wait(lock, [&] { return stopping_ || (job_ && generation_ != seen); });
        if (stopping_) return;
        seen = generation_;
        run_indices(*job_, lock);
    }
}

void ThreadPool::parallel_for(std::size_t count, const std::function<void(std::size_t)>& body) {
    if (count == 0) return;
    std::lock_guard submit(submit_mutex_);
    Job job;
    job.body = &body;
    job.count = count;
    std::unique_lock lock(mutex_);
    job_ = &job;
    ++generation_;
    if (count > 1) work_ready_.notify_all();
    run_indices(job, lock);
    job_done_.wait(lock, [&] { return job.done == job.count; });
    job_ = nullptr;
    lock.unlock();
    if (job.error) std::rethrow_exception(job.error);
}

}  // namespace hrr
