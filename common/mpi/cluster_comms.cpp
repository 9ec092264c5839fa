#include "common/mpi/cluster_comms.hpp"

#include <sys/prctl.h>

#include <stdexcept>
#include <thread>

namespace hrr::mpi {

ClusterComms::ClusterComms(MPI_Comm world) {
    MPI_Comm_rank(world, &rank_);
    MPI_Comm_size(world, &size_);
    MPI_Comm_dup(world, &frames_);
    MPI_Comm_dup(world, &control_);
    MPI_Comm_split(world, rank_ == gateway_rank ? MPI_UNDEFINED : 1, rank_, &display_nodes_);
    for (MPI_Comm c : {frames_, control_, display_nodes_})
        if (c != MPI_COMM_NULL) MPI_Comm_set_errhandler(c, MPI_ERRORS_RETURN);
}

ClusterComms::~ClusterComms() {
    for (MPI_Comm* c : {&frames_, &control_, &display_nodes_})
        if (*c != MPI_COMM_NULL) MPI_Comm_free(c);
}

std::chrono::microseconds IdleBackoff::next_wait() {
    if (hot_left_ > 0) {
        --hot_left_;
        return std::chrono::microseconds(0);
    }
    if (hot_for_.count() > 0 && std::chrono::steady_clock::now() - busy_at_ < hot_for_) return std::chrono::microseconds(0);
    const auto wait = wait_;
    wait_ = std::min(std::chrono::microseconds(1000), wait_ * 2);
    return wait;
}

void IdleBackoff::idle() {
    const auto wait = next_wait();
    if (wait.count() > 0) std::this_thread::sleep_for(wait);
}

MpiRuntime::MpiRuntime(int* argc, char*** argv) {
    // The MPI thread's short sleeps (IdleBackoff: 20 µs and up) would otherwise each run 50 µs long, the
    // kernel's default timer slack, which is most of a tile's latency budget. Threads started after this
    // (the io thread, pools) inherit it, which costs them nothing: they sleep on events, not timers.
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    if (provided < MPI_THREAD_FUNNELED) {
        MPI_Finalize();
        throw std::runtime_error("MPI does not offer MPI_THREAD_FUNNELED");
    }
}

MpiRuntime::~MpiRuntime() { MPI_Finalize(); }

}  // namespace hrr::mpi
