// hrr-launch's parts (CONFIG.md §1): the mpirun line from the config, shell quoting for --dry-run,
// and finding rank 0 among mpirun's descendants to relay signals to.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "common/config/config_loader.hpp"
#include "gateway/launch/mpirun_command.hpp"
#include "gateway/launch/process_tree.hpp"
#include "gateway/launch/signal_relay.hpp"

using namespace hrr;
using namespace hrr::launch;

namespace {

config::ClusterConfig three_nodes() {
    auto document = config::default_config();
    document["nodes"] = {{{"rank", 2}, {"host", "wall-b"}}, {{"rank", 1}, {"host", "wall-a"}}, {{"rank", 3}, {"host", "wall-a"}}};
    auto screen = document["screens"][0];
    document["screens"] = nlohmann::json::array();
    for (int rank : {1, 2, 3}) {
        screen["name"] = "s" + std::to_string(rank);
        screen["node"] = rank;
        document["screens"].push_back(screen);
    }
    auto parsed = config::parse_config(document, ".");
    EXPECT_TRUE(parsed.config) << (parsed.errors.empty() ? "" : parsed.errors.front().line());
    return *parsed.config;
}

std::string joined(const std::vector<std::string>& words) { return shell_line(words); }

}  // namespace

TEST(MpirunCommand, LocalRunsEveryRankHereOversubscribed) {
    LaunchOptions o;
    o.config_file = "/etc/hrr/cluster.json";
    o.local = true;
    o.as_root = true;
    o.gateway = "/opt/hrr/bin/hrr-gateway";
    o.displaynode = "/opt/hrr/bin/hrr-displaynode";
    EXPECT_EQ(joined(mpirun_command(three_nodes(), o)),
              "mpirun --allow-run-as-root --bind-to none --oversubscribe -n 1 -x GLIBC_TUNABLES=glibc.malloc.hugetlb=1 /opt/hrr/bin/hrr-gateway "
              "--config /etc/hrr/cluster.json : -n 3 -x GLIBC_TUNABLES=glibc.malloc.hugetlb=1 /opt/hrr/bin/hrr-displaynode --config /etc/hrr/cluster.json");
}

TEST(MpirunCommand, EachRankOnItsHostInRankOrderRankZeroHere) {
    LaunchOptions o;
    o.config_file = "/etc/hrr/cluster.json";
    o.gateway_args = {"--log-level", "debug"};
    EXPECT_EQ(joined(mpirun_command(three_nodes(), o)),
              "mpirun --bind-to none "
              "--host localhost:1 -n 1 -x GLIBC_TUNABLES=glibc.malloc.hugetlb=1 hrr-gateway --config /etc/hrr/cluster.json --log-level debug : "
              "--host wall-a:2 -n 1 -x GLIBC_TUNABLES=glibc.malloc.hugetlb=1 hrr-displaynode --config /etc/hrr/cluster.json --log-level debug : "
              "--host wall-b:1 -n 1 -x GLIBC_TUNABLES=glibc.malloc.hugetlb=1 hrr-displaynode --config /etc/hrr/cluster.json --log-level debug : "
              "--host wall-a:2 -n 1 -x GLIBC_TUNABLES=glibc.malloc.hugetlb=1 hrr-displaynode --config /etc/hrr/cluster.json --log-level debug");
}

TEST(MpirunCommand, KeepsTheLaunchersGlibcTunablesAndAnOperatorsHugePageChoiceInEveryAppContext) {
    LaunchOptions o;
    o.config_file = "/etc/hrr/cluster.json";
    const auto tunables_word = [&](std::optional<std::string> tunables) {
        o.glibc_tunables = std::move(tunables);
        const auto argv = mpirun_command(three_nodes(), o);
        // What follows each -x: one for each app context (the gateway's and the nodes', or one each with --local), all alike.
        std::vector<std::string> words;
        for (auto x = std::find(argv.begin(), argv.end(), "-x"); x != argv.end() && x + 1 != argv.end(); x = std::find(x + 1, argv.end(), "-x"))
            words.push_back(*(x + 1));
        EXPECT_EQ(words.size(), std::size_t(std::count(argv.begin(), argv.end(), ":") + 1));
        if (words.empty() || std::count(words.begin(), words.end(), words.front()) != std::ptrdiff_t(words.size())) return std::string("(not alike)");
        return words.front();
    };
    for (bool local : {false, true}) {
        o.local = local;
        EXPECT_EQ(tunables_word(std::nullopt), "GLIBC_TUNABLES=glibc.malloc.hugetlb=1") << local;
        EXPECT_EQ(tunables_word("glibc.malloc.arena_max=2"), "GLIBC_TUNABLES=glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1") << local;
        EXPECT_EQ(tunables_word("glibc.malloc.hugetlb=0"), "GLIBC_TUNABLES=glibc.malloc.hugetlb=0") << local;
    }
}

TEST(ShellLine, QuotesWhatAShellWouldSplitOrExpand) {
    EXPECT_EQ(shell_line({"a", "b c", "it's", "$HOME", "", "x=1,y:2"}), "a 'b c' 'it'\\''s' '$HOME' '' x=1,y:2");
}

TEST(ProcessTree, FindsAGrandchildByNameAndNotOthers) {
    // A child shell that starts a grandchild named "sleep".
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        execl("/bin/sh", "sh", "-c", "sleep 30; true", static_cast<char*>(nullptr));
        _exit(127);
    }
    std::optional<pid_t> found;
    for (int i = 0; i < 200 && !found; ++i) {  // the shell forks its sleep within moments
        found = find_descendant(child, "sleep");
        if (!found) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(found);
    EXPECT_NE(*found, child);
    EXPECT_FALSE(find_descendant(child, "hrr-gateway"));
    EXPECT_FALSE(find_descendant(getpid() + 1000000, "sleep")) << "not under an unknown pid";
    kill(*found, SIGTERM);
    int status = 0;
    waitpid(child, &status, 0);
}

// hrr-launch's signals, on a clock the test owns.
namespace {
using RelayClock = launch::SignalRelay::Clock;
const RelayClock::time_point t0{std::chrono::hours(1)};
launch::RelayAction to(launch::RelayAction::To where, int signal) { return {where, signal}; }
}  // namespace

TEST(SignalRelay, ASignalWaitsForRankZeroAndGoesToItOnceItIsThere) {
    launch::SignalRelay relay;
    EXPECT_FALSE(relay.on_signal(SIGTERM, t0));
    EXPECT_TRUE(relay.pending());
    EXPECT_FALSE(relay.poll(false, t0 + std::chrono::seconds(4)));
    EXPECT_EQ(relay.poll(true, t0 + std::chrono::seconds(4)), to(launch::RelayAction::To::rank0, SIGTERM));
    EXPECT_FALSE(relay.pending());
    EXPECT_FALSE(relay.poll(true, t0 + std::chrono::seconds(5)));
}

TEST(SignalRelay, AStopThatFindsNoRankZeroGoesToMpirunAfterFiveSecondsAReloadIsDropped) {
    launch::SignalRelay relay;
    relay.on_signal(SIGINT, t0);
    EXPECT_FALSE(relay.poll(false, t0 + std::chrono::seconds(5)));
    EXPECT_EQ(relay.poll(false, t0 + std::chrono::milliseconds(5001)), to(launch::RelayAction::To::mpirun, SIGINT));
    relay.on_signal(SIGHUP, t0 + std::chrono::seconds(6));
    EXPECT_EQ(relay.poll(false, t0 + std::chrono::seconds(12)), to(launch::RelayAction::To::dropped, SIGHUP)) << "a reload would end the job";
}

TEST(SignalRelay, AStopRepeatedMoreThanTenSecondsAfterTheFirstGoesToMpirunAtOnce) {
    launch::SignalRelay relay;
    relay.on_signal(SIGTERM, t0);
    EXPECT_EQ(relay.poll(true, t0), to(launch::RelayAction::To::rank0, SIGTERM));
    EXPECT_FALSE(relay.on_signal(SIGTERM, t0 + std::chrono::seconds(10))) << "within 10 s: rank 0 again";
    EXPECT_EQ(relay.poll(true, t0 + std::chrono::seconds(10)), to(launch::RelayAction::To::rank0, SIGTERM));
    EXPECT_EQ(relay.on_signal(SIGINT, t0 + std::chrono::milliseconds(10001)), to(launch::RelayAction::To::mpirun, SIGINT)) << "rank 0 is stuck";
    EXPECT_FALSE(relay.pending());
    EXPECT_FALSE(relay.on_signal(SIGHUP, t0 + std::chrono::seconds(20))) << "a reload never goes to mpirun";
    EXPECT_EQ(relay.poll(true, t0 + std::chrono::seconds(20)), to(launch::RelayAction::To::rank0, SIGHUP));
}
