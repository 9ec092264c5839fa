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

// Sleeps between polls of MPI, growing from 20 µs to 1 ms while nothing happens.
class IdleBackoff {
public:
    void idle();
    // The wait idle() would sleep, grown for next time: for a caller that waits on something of its own.
    std::chrono::microseconds next_wait();
    void busy() { wait_ = std::chrono::microseconds(20); }

private:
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
