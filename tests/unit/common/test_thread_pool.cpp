#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <stdexcept>

#include "common/concurrency/thread_pool.hpp"

TEST(ThreadPool, RunsEveryIndexOnce) {
    hrr::ThreadPool pool(3);
    for (std::size_t n : {0u, 1u, 2u, 7u, 1000u}) {
        std::vector<std::atomic<int>> hits(n);
        pool.parallel_for(n, [&](std::size_t i) { ++hits[i]; });
        for (auto& h : hits) EXPECT_EQ(h.load(), 1);
    }
}

TEST(ThreadPool, UsesMoreThanOneThread) {
    hrr::ThreadPool pool(2);
    std::atomic<int> inside{0}, most{0};
    std::mutex m;
    std::condition_variable both_in;
    // Two bodies that each wait (bounded) for the other: only parallel execution lets both see two.
    pool.parallel_for(2, [&](std::size_t) {
        std::unique_lock lock(m);
        const int now = ++inside;
        most = std::max(most.load(), now);
        both_in.notify_all();
        both_in.wait_for(lock, std::chrono::seconds(5), [&] { return inside.load() == 2; });
    });
    EXPECT_EQ(most.load(), 2);
}

TEST(ThreadPool, RethrowsTheFirstExceptionAfterAllFinished) {
    hrr::ThreadPool pool(2);
    std::atomic<int> ran{0};
    EXPECT_THROW(pool.parallel_for(50,
                                   [&](std::size_t i) {
                                       ++ran;
                                       if (i == 10) throw std::runtime_error("tile 10");
                                   }),
                 std::runtime_error);
    EXPECT_EQ(ran.load(), 50);
    pool.parallel_for(3, [&](std::size_t) { ++ran; });  // still usable
    EXPECT_EQ(ran.load(), 53);
}
