// The display nodes' swap barrier over real MPI ranks (mpirun -np 4): rank 0
// is the gateway and not in it; ranks 1–3 agree each round on the newest frame
// complete on all of them, and a node later than the timeout is not waited for,
// after which the rounds meet again.
#include <gtest/gtest.h>
#include <mpi.h>

#include <csignal>
#include <optional>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "common/mpi/cluster_comms.hpp"
#include "displaynode/store/mpi_swap_barrier.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using namespace std::chrono_literals;

namespace {

// Each rank's answers (newest common frame, 0 for none, -1 for a late swap), gathered on rank 0 by round.
std::vector<std::vector<long>> gathered(const std::vector<long>& mine, int world) {
    std::vector<long> all(mine.size() * std::size_t(world));
    MPI_Gather(mine.data(), int(mine.size()), MPI_LONG, all.data(), int(mine.size()), MPI_LONG, 0, MPI_COMM_WORLD);
    std::vector<std::vector<long>> by_rank(static_cast<std::size_t>(world));
    for (int r = 0; r < world; ++r) by_rank[std::size_t(r)].assign(all.begin() + long(r) * long(mine.size()), all.begin() + long(r + 1) * long(mine.size()));
    return by_rank;
}

// The newest common frame (0: none); -1 gave up waiting; -2 late, and this node was; -3 late, another was.
long answer(const std::optional<SwapRound>& r) {
    if (!r) return -1;
    if (r->late) return r->this_node_late ? -2 : -3;
    return long(newest_common(r->frames).value_or(0));
}

}  // namespace

TEST(MpiSwapBarrier, EveryNodeAgreesOnTheNewestFrameCompleteOnAll) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    constexpr int rounds = 20;
    std::vector<long> mine(rounds, 0);
    if (comms.rank() != 0) {
        MpiSwapBarrier barrier(comms.display_nodes());
        for (int round = 0; round < rounds; ++round) {
            // Node r has frames 1…round+1, except that node 2 lost every frame divisible by 5.
            std::vector<std::uint64_t> complete;
            for (std::uint64_t f = 1; f <= std::uint64_t(round + 1); ++f)
                if (!(comms.rank() == 2 && f % 5 == 0)) complete.push_back(f);
            mine[std::size_t(round)] = answer(barrier.arrive(window_of(complete), 5s));
        }
    }
    const auto all = gathered(mine, comms.size());
    if (comms.rank() != 0) return;
    for (int round = 0; round < rounds; ++round) {
        const long expected = (round + 1) % 5 == 0 ? round : round + 1;  // node 2 holds the others back by one
        for (int r = 1; r < comms.size(); ++r) EXPECT_EQ(all[std::size_t(r)][std::size_t(round)], expected) << "rank " << r << " round " << round;
    }
}

TEST(MpiSwapBarrier, ALateNodeIsNotWaitedForAndTheRoundsMeetAgain) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    constexpr int late_rank = 3, rounds = 10;
    std::vector<long> mine(rounds, 0), waited_ms(rounds, 0);
    MPI_Barrier(MPI_COMM_WORLD);
    const auto start = std::chrono::steady_clock::now();
    if (comms.rank() != 0) {
        MpiSwapBarrier barrier(comms.display_nodes());
        for (int round = 0; round < rounds; ++round) {
            // Rounds on a common clock, as the gateway's ticks drive them; one node stalls through four.
            auto at = start + round * 100ms;
            if (comms.rank() == late_rank && round == 1) at = start + 450ms;
            std::this_thread::sleep_until(at);
            const auto arrived = std::chrono::steady_clock::now();
            mine[std::size_t(round)] = answer(barrier.arrive(window_of(std::vector<std::uint64_t>{std::uint64_t(round + 1)}), 150ms));
            waited_ms[std::size_t(round)] = long(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - arrived).count());
        }
    }
    const auto all = gathered(mine, comms.size());
    const auto waits = gathered(waited_ms, comms.size());
    if (comms.rank() != 0) return;
    for (int r = 1; r < comms.size(); ++r) {
        if (r == late_rank) continue;
        EXPECT_GE(waits[std::size_t(r)][1], 140) << "rank " << r << " waited its timeout for the late node once";
        for (int round = 2; round <= 4; ++round)
            EXPECT_LT(waits[std::size_t(r)][std::size_t(round)], 75) << "rank " << r << " round " << round << ": a node known late is not waited for again";
    }
    for (int r = 1; r < comms.size(); ++r) {
        EXPECT_EQ(all[std::size_t(r)][0], 1) << "rank " << r;
        if (r != late_rank) {
            EXPECT_EQ(all[std::size_t(r)][1], -1) << "rank " << r << " waited no longer than its timeout";
        } else {
            EXPECT_EQ(all[std::size_t(r)][1], -2) << "the late node knows its round was late, and that it was the late one";
        }
        EXPECT_EQ(all[std::size_t(r)][rounds - 1], rounds) << "rank " << r << ": the rounds meet again once the late node is back";
    }
}

// A node stopped (SIGSTOP, by a child process) 10 ms after it arrived in time, for twice the timeout,
// while the others arrive and wait; `stopped` is its world rank. Each display node's answer, on rank 0.
std::vector<long> answers_when_stopped(int stopped) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    std::vector<long> mine(1, 0);
    {
        std::optional<MpiSwapBarrier> barrier;
        if (comms.rank() != 0) barrier.emplace(comms.display_nodes());
        const auto window = window_of(std::vector<std::uint64_t>{4, 5});
        MPI_Barrier(MPI_COMM_WORLD);
        const auto start = std::chrono::steady_clock::now();
        if (comms.rank() == stopped) {
            const pid_t me = getpid();
            if (fork() == 0) {  // stops this rank 10 ms into its wait, for twice its timeout
                std::this_thread::sleep_for(10ms);
                kill(me, SIGSTOP);
                std::this_thread::sleep_for(400ms);
                kill(me, SIGCONT);
                _exit(0);
            }
            mine[0] = answer(barrier->arrive(window, 200ms));
            waitpid(-1, nullptr, 0);
        } else if (comms.rank() != 0) {
            std::this_thread::sleep_until(start + 40ms);  // the other node is stopped by now, having arrived
            mine[0] = answer(barrier->arrive(window, 200ms));
        }
        if (barrier) {
            EXPECT_TRUE(barrier->finish(2s));
        }
    }
    const auto all = gathered(mine, comms.size());
    std::vector<long> by_node;
    for (int r = 1; r < comms.size(); ++r) by_node.push_back(all[std::size_t(r)][0]);
    return by_node;
}

// Whichever node is stopped, the first, one in the middle or the last: its part reached the others when
// it posted it, so they have their answer in time, and on waking past its deadline it takes that answer
// too: every node switches. (Over an allreduce, the first display node's stop held the others' answer back
// until it woke: they gave up, it then switched alone — answers 5, -1, -1; docs/RELIABILITY.md.)
TEST(MpiSwapBarrier, ANodeStoppedAfterArrivingInTimeWakesWithTheAnswerTheOthersHadWhicheverItIs) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    for (const int stopped : {1, (comms.size() + 1) / 2, comms.size() - 1}) {
        const auto answers = answers_when_stopped(stopped);
        if (comms.rank() != 0) continue;
        for (std::size_t n = 0; n < answers.size(); ++n)
            EXPECT_EQ(answers[n], 5) << "display node " << n + 1 << " (world rank " << n + 1 << "), with world rank " << stopped << " stopped";
    }
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    mpi::MpiRuntime runtime(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) ::testing::GTEST_FLAG(print_time) = false;
    const int result = RUN_ALL_TESTS();
    int worst = 0;
    MPI_Allreduce(&result, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return worst;
}
