// Callbacks that outlive their target: after revoke() none runs, and revoke() waits for one that is running.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <thread>

#include "common/concurrency/callback_guard.hpp"

using hrr::CallbackGuard;

TEST(CallbackGuard, WrappedCallbacksRunUntilRevoked) {
    int calls = 0;
    std::function<void(int)> callback;
    {
        CallbackGuard guard;
        callback = guard.wrap([&](int n) { calls += n; });
        callback(2);
        EXPECT_EQ(calls, 2);
    }  // the guard's owner is gone
    callback(5);
    EXPECT_EQ(calls, 2);
}

TEST(CallbackGuard, RevokeWaitsForACallbackThatIsRunning) {
    CallbackGuard guard;
    std::promise<void> entered, release;
    std::atomic<bool> finished{false};
    auto callback = guard.wrap([&] {
        entered.set_value();
        release.get_future().wait();
        finished = true;
    });
    std::thread caller(callback);
    entered.get_future().wait();
    auto revoking = std::async(std::launch::async, [&] { guard.revoke(); });
    EXPECT_EQ(revoking.wait_for(std::chrono::milliseconds(100)), std::future_status::timeout) << "revoke() returned while the callback ran";
    release.set_value();
    revoking.get();
    EXPECT_TRUE(finished);
    caller.join();
}
