#pragma once
// CONFIG.md §5 `motion_to_photon_ms`, on the gateway's clock: a tracking datagram that changed the head pose
// or N arrives → the last display node's report of a swap of a tick drawn with it. The request loop says
// which tick first carried each such datagram (ticked), the fan-out passes each node's report of a swap
// that showed motion (swapped): a node sent only its newest tick draws a later one, which carries the
// datagram's motion too, so a swap of any tick at or after it ends the sample for that node. Over the last
// 1000 samples. The caller passes the time; any thread may call (the tick on the io thread, the reports
// on the MPI thread, the figures on the status thread).

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <span>
#include <vector>

#include "common/time/clock.hpp"

namespace hrr::gateway {

class MotionToPhoton {
public:
    using Clock = SteadyClock;
    // The display ranks whose swaps count; with none, no sample is ever taken.
    explicit MotionToPhoton(std::vector<int> display_ranks);

    // Tick `tick` is the first drawn with the datagrams that arrived at `arrivals`.
    void ticked(std::uint64_t tick, std::span<const Clock::time_point> arrivals);
    // `rank` swapped images drawn for `tick` (a rank not named at construction is ignored).
    void swapped(int rank, std::uint64_t tick, Clock::time_point now);

    struct Figures {
        std::optional<double> p50, p99;  // ms; none before the first sample
        std::uint64_t samples = 0;       // since start
        double sum_ms = 0;               // of every sample since start
        std::uint64_t abandoned = 0;     // datagrams let go before every node swapped with them (too many waiting)
    };
    Figures figures() const;
    // Datagrams wait for a node's swap: its report is to be taken at once, or the wait for it is measured too.
    bool waiting() const;

    static constexpr std::size_t window = 1000;
    // Datagrams waiting for swaps: a node that stopped swapping must not make them pile up, nor hold the
    // figures back: a datagram no longer than this is let go (counted as abandoned) at the next report.
    static constexpr std::size_t max_waiting = 4096;
    static constexpr std::chrono::seconds max_wait{1};
    // `rank` has stopped (it said so): its swaps are no longer waited for.
    void node_done(int rank);

private:
    struct Waiting {
        std::uint64_t tick;
        Clock::time_point arrived;
    };
    mutable std::mutex mutex_;
    std::map<int, std::uint64_t> newest_swap_;  // each display rank's newest tick swapped (0: none yet)
    std::set<int> done_;
    std::deque<Waiting> waiting_;               // in tick order
    std::deque<double> samples_ms_;             // the last `window`
    std::uint64_t samples_ = 0, abandoned_ = 0;
    double sum_ms_ = 0;
};

// The value at `fraction` (0…1) of `sorted` (ascending, not empty): the element at index ⌊n · fraction⌋, the last for 1.
double percentile_of_sorted(std::span<const double> sorted, double fraction);

}  // namespace hrr::gateway
