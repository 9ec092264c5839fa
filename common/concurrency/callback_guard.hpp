#pragma once
// For callbacks that can outlive the object they call into (an Asio
// session's handlers outlive a server that is being destroyed): wrap() them,
// and once revoke() has returned, no wrapped callback runs, and none is still
// running. The owner calls revoke() first thing in its destructor.
//
// A wrapped callback must not call revoke() itself, nor run another wrapped
// callback of the same guard on its own stack.

#include <memory>
#include <shared_mutex>
#include <utility>

namespace hrr {

class CallbackGuard {
public:
    CallbackGuard() = default;
    CallbackGuard(const CallbackGuard&) = delete;
    CallbackGuard& operator=(const CallbackGuard&) = delete;
    ~CallbackGuard() { revoke(); }

    // Waits for callbacks that are running, then turns every wrapped one into a no-op.
    void revoke() {
        std::unique_lock lock(state_->mutex);
        state_->alive = false;
    }

    template <class F>
    auto wrap(F callback) const {
        return [state = std::weak_ptr<State>(state_), callback = std::move(callback)](auto&&... args) {
            const auto s = state.lock();
            if (!s) return;
            std::shared_lock lock(s->mutex);
            if (s->alive) callback(std::forward<decltype(args)>(args)...);
        };
    }

private:
    struct State {
        std::shared_mutex mutex;
        bool alive = true;
    };
    std::shared_ptr<State> state_ = std::make_shared<State>();
};

}  // namespace hrr
