#include "gateway/launch/signal_relay.hpp"

#include <csignal>

namespace hrr::launch {

std::optional<RelayAction> SignalRelay::on_signal(int signal, Clock::time_point now) {
    const bool stop = signal == SIGTERM || signal == SIGINT;
    if (stop && first_stop_ && now - *first_stop_ > stuck_after) return RelayAction{RelayAction::To::mpirun, signal};
    if (stop && !first_stop_) first_stop_ = now;
    pending_ = signal;  // a newer signal replaces one still waiting: the last word counts
    pending_since_ = now;
    return std::nullopt;
}

std::optional<RelayAction> SignalRelay::poll(bool rank0_found, Clock::time_point now) {
    if (!pending_) return std::nullopt;
    const int signal = pending_;
    if (rank0_found) {
        pending_ = 0;
        return RelayAction{RelayAction::To::rank0, signal};
    }
    if (now - pending_since_ <= find_rank0_for) return std::nullopt;
    pending_ = 0;
    return RelayAction{signal == SIGHUP ? RelayAction::To::dropped : RelayAction::To::mpirun, signal};
}

}  // namespace hrr::launch
