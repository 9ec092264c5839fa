#pragma once
// What hrr-launch does with the signals it is sent (CONFIG.md §1), as a state machine with no I/O and no
// clock of its own: SIGTERM, SIGINT and SIGHUP go to rank 0 (hrr-gateway), which stops or reloads the job
// cleanly; one that came before rank 0 was there is relayed once it is. A stop that finds no rank 0 within
// 5 s goes to mpirun itself, and so does a stop repeated more than 10 s after the first (rank 0 is stuck):
// Open MPI then kills the ranks. A reload is never sent to mpirun, which would end the job: it is dropped.

#include <chrono>
#include <optional>

namespace hrr::launch {

struct RelayAction {
    enum class To { rank0, mpirun, dropped };
    To to;
    int signal;
    bool operator==(const RelayAction&) const = default;
};

class SignalRelay {
public:
    using Clock = std::chrono::steady_clock;
    static constexpr std::chrono::seconds find_rank0_for{5};
    static constexpr std::chrono::seconds stuck_after{10};

    // `signal` came at `now`: an action at once (a stop repeated past stuck_after), or it waits for rank 0.
    std::optional<RelayAction> on_signal(int signal, Clock::time_point now);
    // Whether a signal waits for rank 0 (then poll often).
    bool pending() const { return pending_ != 0; }
    // Rank 0 found, or not, at `now`: what becomes of the waiting signal.
    std::optional<RelayAction> poll(bool rank0_found, Clock::time_point now);

private:
    int pending_ = 0;
    Clock::time_point pending_since_;
    std::optional<Clock::time_point> first_stop_;
};

}  // namespace hrr::launch
