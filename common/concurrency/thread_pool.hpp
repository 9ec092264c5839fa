#pragma once
// A fixed set of worker threads for pixel work (tile encode and decode). Idle
// workers block on a condition variable; nothing spins. parallel_for is the
// one entry point: it returns when every index has run, and the calling
// thread works too, so a pool of N threads plus the caller uses N + 1 cores.

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hrr {

class ThreadPool {
public:
    // threads = total parallelism wanted, including the caller (0: all cores).
    explicit ThreadPool(unsigned threads = 0);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    unsigned parallelism() const { return static_cast<unsigned>(workers_.size()) + 1; }

    // Runs body(i) for i in [0, count), spread over the pool and the caller.
    // The first exception thrown by a body is rethrown here once all finished.
    void parallel_for(std::size_t count, const std::function<void(std::size_t)>& body);

private:
    struct Job {
        const std::function<void(std::size_t)>* body = nullptr;
        std::size_t count = 0;
        std::size_t next = 0;
        std::size_t done = 0;
        std::exception_ptr error;
    };
    void worker_loop();
    void run_indices(Job& job, std::unique_lock<std::mutex>& lock);

    std::mutex mutex_;
    std::condition_variable work_ready_;
    std::condition_variable job_done_;
    std::mutex submit_mutex_;  // one parallel_for at a time
    Job* job_ = nullptr;
    std::uint64_t generation_ = 0;
    bool stopping_ = false;
    std::vector<std::thread> workers_;
};

}  // namespace hrr
