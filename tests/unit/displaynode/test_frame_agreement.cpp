// Which frame every node shows: the newest complete on all of them, from the
// nodes' windows combined in any order; and the in-process swap barrier that
// carries them, with a node later than the timeout.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "displaynode/store/swap_barrier.hpp"

using namespace hrr::displaynode;
using namespace std::chrono_literals;

namespace {
FrameWindow of(std::vector<std::uint64_t> complete) { return window_of(complete); }
}  // namespace

TEST(FrameAgreement, TheNewestFrameCompleteOnEveryNode) {
    const FrameWindow a = of({3, 4, 5}), b = of({4, 5, 6}), c = of({2, 4});
    EXPECT_EQ(newest_common(combine(combine(a, b), c)), 4u);
    EXPECT_EQ(combine(combine(a, b), c), combine(a, combine(b, c))) << "associative";
    EXPECT_EQ(combine(a, b), combine(b, a)) << "commutative";
    EXPECT_EQ(newest_common(combine(a, b)), 5u);
    EXPECT_EQ(newest_common(a), 5u);
}

TEST(FrameAgreement, NoCommonFrameAndNodesWithoutFrames) {
    EXPECT_FALSE(newest_common(combine(of({1, 2}), of({3, 4}))));
    EXPECT_FALSE(newest_common(combine(of({1, 2}), of({}))));
    EXPECT_FALSE(newest_common(of({})));
    // A frame 64 or more below another node's newest is outside the window: not agreed on.
    EXPECT_FALSE(newest_common(combine(of({1}), of({1, 65}))));
    EXPECT_EQ(newest_common(combine(of({2}), of({2, 65}))), 2u);
}

TEST(FrameAgreement, ANodeThatLostAFrameHoldsTheOthersBackByOneFrameOnly) {
    // Node 2 lost frame 7; the others have it. 6 is shown until node 2 completes 8.
    EXPECT_EQ(newest_common(combine(of({5, 6, 7}), of({5, 6}))), 6u);
    EXPECT_EQ(newest_common(combine(of({6, 7, 8}), of({6, 8}))), 8u);
}

TEST(SwapRound, LateIsMoreThanHalfTheTimeoutBetweenTheFirstAndTheLastNode) {
    const FrameWindow w = of({1});
    EXPECT_FALSE(swap_round(w, 1000, 1000 + 100'000'000, 1000, 250ms).late);
    const SwapRound late = swap_round(w, 1000, 1000 + 130'000'000, 1000 + 130'000'000, 250ms);
    EXPECT_TRUE(late.late);
    EXPECT_TRUE(late.this_node_late);
    EXPECT_FALSE(swap_round(w, 1000, 1000 + 130'000'000, 1000, 250ms).this_node_late) << "the first node was not the late one";
}

TEST(InProcessSwapBarrier, EveryNodeLeavesWithTheSameAnswer) {
    InProcessSwapBarrier barrier(3);
    std::vector<std::optional<SwapRound>> answers(3);
    std::vector<std::thread> nodes;
    const std::vector<std::vector<std::uint64_t>> complete{{1, 2, 3}, {2, 3}, {3, 4}};
    for (int i = 0; i < 3; ++i)
        nodes.emplace_back([&, i] {
            InProcessSwapBarrier::Member member(barrier);
            answers[std::size_t(i)] = member.arrive(window_of(complete[std::size_t(i)]), 5s);
        });
    for (auto& t : nodes) t.join();
    for (const auto& a : answers) {
        ASSERT_TRUE(a);
        EXPECT_EQ(newest_common(a->frames), 3u);
        EXPECT_FALSE(a->late);
    }
}

TEST(InProcessSwapBarrier, ALateNodeIsNotWaitedForAndTheNextRoundMeetsAgain) {
    InProcessSwapBarrier barrier(2);
    std::optional<SwapRound> punctual_first, punctual_second, late_first, late_second;
    std::atomic<bool> late_back{false};
    std::thread punctual([&] {
        InProcessSwapBarrier::Member m(barrier);
        punctual_first = m.arrive(window_of(std::vector<std::uint64_t>{1}), 150ms);
        while (!late_back) std::this_thread::sleep_for(1ms);  // its next tick comes after the late node's return
        punctual_second = m.arrive(window_of(std::vector<std::uint64_t>{1, 2}), 5s);
    });
    std::thread late([&] {
        InProcessSwapBarrier::Member m(barrier);
        std::this_thread::sleep_for(300ms);
        late_first = m.arrive(window_of(std::vector<std::uint64_t>{1}), 150ms);  // the other has left this round
        late_back = true;
        late_second = m.arrive(window_of(std::vector<std::uint64_t>{2}), 5s);
    });
    punctual.join();
    late.join();
    EXPECT_FALSE(punctual_first) << "the late node was not waited for beyond the timeout";
    ASSERT_TRUE(late_first);
    EXPECT_TRUE(late_first->late) << "the late node learns that its round was late: it switches no frame either";
    EXPECT_TRUE(late_first->this_node_late) << "and that it was the late one";
    ASSERT_TRUE(punctual_second);
    ASSERT_TRUE(late_second);
    EXPECT_EQ(newest_common(punctual_second->frames), 2u) << "the second arrivals met each other";
    EXPECT_EQ(punctual_second->frames, late_second->frames);
}

TEST(InProcessSwapBarrier, ANodeKnownLateIsNotWaitedForAgainUntilItIsBack) {
    InProcessSwapBarrier barrier(2);
    std::vector<std::optional<SwapRound>> punctual_answers, late_answers;
    std::vector<std::chrono::milliseconds> punctual_waits;
    std::atomic<bool> punctual_done_three{false}, late_back{false};
    std::thread punctual([&] {
        InProcessSwapBarrier::Member m(barrier);
        for (int round = 0; round < 3; ++round) {
            const auto at = std::chrono::steady_clock::now();
            punctual_answers.push_back(m.arrive(window_of(std::vector<std::uint64_t>{1}), 150ms));
            punctual_waits.push_back(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - at));
        }
        punctual_done_three = true;
        while (!late_back) std::this_thread::sleep_for(1ms);
        punctual_answers.push_back(m.arrive(window_of(std::vector<std::uint64_t>{1, 2}), 5s));
    });
    std::thread late([&] {
        InProcessSwapBarrier::Member m(barrier);
        while (!punctual_done_three) std::this_thread::sleep_for(1ms);  // stalled through three rounds
        for (int round = 0; round < 3; ++round) late_answers.push_back(m.arrive(window_of(std::vector<std::uint64_t>{2}), 5s));
        late_back = true;
        late_answers.push_back(m.arrive(window_of(std::vector<std::uint64_t>{2}), 5s));
    });
    punctual.join();
    late.join();
    ASSERT_EQ(punctual_waits.size(), 3u);
    EXPECT_GE(punctual_waits[0], 140ms) << "the first round waits its timeout";
    EXPECT_LT(punctual_waits[1], 75ms) << "later rounds do not wait again for a node known late";
    EXPECT_LT(punctual_waits[2], 75ms);
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(punctual_answers[std::size_t(i)]) << "no answer, so no frame switched, round " << i;
    for (int i = 1; i < 3; ++i) {
        ASSERT_TRUE(late_answers[std::size_t(i)]);
        EXPECT_TRUE(late_answers[std::size_t(i)]->late) << "round " << i << ": the other left it after a short wait: nobody switches on it";
    }
    ASSERT_TRUE(punctual_answers[3]);
    ASSERT_TRUE(late_answers[3]);
    EXPECT_EQ(newest_common(punctual_answers[3]->frames), 2u) << "the rounds meet again once the late node is back";
    EXPECT_EQ(punctual_answers[3]->frames, late_answers[3]->frames);
}
