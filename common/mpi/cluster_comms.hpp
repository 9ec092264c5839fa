#pragma once
// The display cluster's MPI job (CONFIG.md §1: rank 0 the gateway, ranks
// 1…N the display nodes) and its separate communicators (DESIGN.md): one for
// frames (views, tiles, marks), one for control (pose ticks, stop, stats),
// and the display nodes' own for their swap barrier, which the gateway is not
// in. Errors return instead of aborting, so a bad message is a logged error.
//
// Only one thread per process calls MPI (MPI_THREAD_FUNNELED), and idle waits
// never spin a core: Open MPI's blocking calls poll, so waits here test and
// sleep, 20 µs doubling to 1 ms, which costs an idle job close to no CPU.

#include <mpi.h>

#include <chrono>
#include <cstdint>

namespace hrr::mpi {

constexpr int gateway_rank = 0;
constexpr int message_tag = 1;

class ClusterComms {
public:
    // Collective over `world`.
    explicit ClusterComms(MPI_Comm world);
    ~ClusterComms();
    ClusterComms(const ClusterComms&) = delete;
    ClusterComms& operator=(const ClusterComms&) = delete;

    int rank() const { return rank_; }
    int size() const { return size_; }
    MPI_Comm frames() const { return frames_; }
    MPI_Comm control() const { return control_; }
    MPI_Comm display_nodes() const { return display_nodes_; }  // MPI_COMM_NULL on the gateway

private:
    int rank_ = 0, size_ = 1;
    MPI_Comm frames_ = MPI_COMM_NULL, control_ = MPI_COMM_NULL, display_nodes_ = MPI_COMM_NULL;
};

// The pause between polls of MPI. For the first `hot_polls` polls after it was
// made or last busy(), and for `hot_for` after that, none: a message that
// follows another (a tile's data, the next tile of a frame, the completion of a
// send a node is taking) usually comes within microseconds, and a poll of MPI
// costs about one. A large message whose transport copies it in pieces (Open
// MPI's shared memory without CMA, TCP between hosts) moves only while both
// ends call MPI: a rank asleep between pieces stalls it (the fan-out fell from
// 4.5 GB/s to 0.47 with 16 hot polls and no hot time, bench/RESULTS.md). Then
// sleeps growing from 20 µs to 1 ms while nothing happens, so an idle rank
// costs next to no CPU (hot after each message, a node at a 60 Hz tick spends
// about 2.4 % of a core). The clock is read only once the hot polls are spent.
class IdleBackoff {
public:
    explicit IdleBackoff(int hot_polls = 16, std::chrono::microseconds hot_for = std::chrono::microseconds(200))
        : hot_polls_(hot_polls), hot_left_(hot_polls), hot_for_(hot_for), busy_at_(std::chrono::steady_clock::now()) {}
    void idle();
    // The wait idle() would sleep (zero while hot), grown for next time: for a caller that waits on
    // something of its own.
    std::chrono::microseconds next_wait();
    void busy() {
        hot_left_ = hot_polls_;
        wait_ = std::chrono::microseconds(20);
        if (hot_for_.count() > 0) busy_at_ = std::chrono::steady_clock::now();
    }

private:
    int hot_polls_;
    int hot_left_;
    std::chrono::microseconds hot_for_;
    std::chrono::steady_clock::time_point busy_at_;
    std::chrono::microseconds wait_{20};
};

// MPI_Init_thread with MPI_THREAD_FUNNELED, and MPI_Finalize, for main.
class MpiRuntime {
public:
    MpiRuntime(int* argc, char*** argv);
    ~MpiRuntime();
    MpiRuntime(const MpiRuntime&) = delete;
    MpiRuntime& operator=(const MpiRuntime&) = delete;
};

}  // namespace hrr::mpi
