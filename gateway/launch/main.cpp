// hrr-launch: starts the display cluster's MPI job from its config (CONFIG.md §1) and stands between
// it and whoever stops it (systemd, a terminal): SIGTERM, SIGINT and SIGHUP go to world rank 0,
// hrr-gateway, which stops or reloads the whole job cleanly. A signal to mpirun itself would have
// Open MPI kill every rank after a second. It exits with mpirun's status. See --help.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/cli/args.hpp"
#include "common/config/config_loader.hpp"
#include "gateway/launch/mpirun_command.hpp"
#include "gateway/launch/process_tree.hpp"
#include "gateway/launch/signal_relay.hpp"
#include "gateway/running_settings.hpp"

using namespace hrr;
namespace fs = std::filesystem;

namespace {

const std::string usage_text = std::string() +
    "usage: hrr-launch --config FILE [--local] [--dry-run] [--mpirun PATH] [--log-level LEVEL]\n"
    "  --config FILE      the cluster's JSON config (docs/configuration.md); checked first, as --check-config does\n"
    "  --local            every rank on this machine (mpirun --oversubscribe), nodes[].host ignored\n"
    "  --dry-run          print the mpirun line and exit (the files the config names are not looked at,\n"
    "                     as with hrr-gateway --check-config --skip-files)\n"
    "  --mpirun PATH      the mpirun to run (default: mpirun on PATH)\n"
    "  --log-level LEVEL  passed to every rank: trace, debug, info (default), warn, error\n"
    "  -h, --help         this text\n"
    "Rank 0 (hrr-gateway) runs here; display node N runs on nodes[N].host (here when it has none).\n"
    "hrr-gateway and hrr-displaynode are taken from hrr-launch's own directory when they are there.\n"
    "SIGTERM, SIGINT: relayed to rank 0, which says BYE to the remote and stops every rank (exit 0).\n"
    "SIGHUP: relayed to rank 0, which reloads the run-time settings (" + gateway::run_time_setting_names() + ").\n"
    "Exit status: mpirun's (128 + N when it died of signal N); 2 for an invalid config or command line.\n";

// A sibling of this executable when there is one (an installed or built tree), else the name for PATH.
std::string beside_me(const std::string& name) {
    std::error_code ec;
    const fs::path me = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path sibling = me.parent_path() / name;
        if (fs::exists(sibling, ec)) return sibling.string();
    }
    return name;
}

int exit_status_of(int wait_status) {
    if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
    if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    launch::LaunchOptions options;
    std::string config_file;
    bool dry_run = false;
    try {
        Args args(argc, argv);
        while (args.next()) {
            const std::string& a = args.flag();
            if (a == "--config") config_file = args.value();
            else if (a == "--local") options.local = true;
            else if (a == "--dry-run") dry_run = true;
            else if (a == "--mpirun") options.mpirun = args.value();
            else if (a == "--log-level") options.gateway_args = {"--log-level", args.value()};
            else if (a == "-h" || a == "--help") {
                std::fputs(usage_text.c_str(), stdout);
                return 0;
            } else throw std::invalid_argument("unknown option '" + a + "'");
        }
        if (config_file.empty()) throw std::invalid_argument("--config FILE is needed");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrr-launch: %s\n%s", e.what(), usage_text.c_str());
        return 2;
    }
    int exit_code = 0;
    // The head node's process: the keys and the token are checked as rank 0 checks them, unless only the
    // line is asked for (a config prepared for another machine).
    const auto config = config::load_or_report(config_file, "hrr-launch", exit_code, dry_run ? config::NamedFiles::skipped : config::NamedFiles::checked);
    if (!config) return exit_code;

    std::error_code ec;
    options.config_file = fs::weakly_canonical(fs::absolute(config_file), ec);
    options.as_root = geteuid() == 0;
    if (const char* tunables = std::getenv("GLIBC_TUNABLES")) options.glibc_tunables = tunables;
    options.gateway = beside_me("hrr-gateway");
    options.displaynode = beside_me("hrr-displaynode");
    const std::vector<std::string> command = launch::mpirun_command(*config, options);
    if (dry_run) {
        std::printf("%s\n", launch::shell_line(command).c_str());
        return 0;
    }

    // The signals wait for sigtimedwait() below, from before the job starts, so none is lost.
    sigset_t relayed;
    sigemptyset(&relayed);
    for (int s : {SIGTERM, SIGINT, SIGHUP, SIGCHLD}) sigaddset(&relayed, s);
    sigset_t before;
    sigprocmask(SIG_BLOCK, &relayed, &before);
    // systemd's watchdog names hrr-launch's pid; the gateway pings it (NotifyAccess=all), so it must not
    // check the pid against its own.
    unsetenv("WATCHDOG_PID");

    const pid_t launcher = getpid();
    const pid_t mpirun = fork();
    if (mpirun < 0) {
        std::fprintf(stderr, "hrr-launch: fork: %s\n", std::strerror(errno));
        return 1;
    }
    if (mpirun == 0) {
        // Its own process group: a terminal's Ctrl-C reaches hrr-launch alone, which relays it to rank 0.
        // Should hrr-launch itself die, mpirun gets SIGTERM and takes its ranks down: no job is left behind.
        setpgid(0, 0);
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != launcher) _exit(1);  // hrr-launch died before prctl took
        sigprocmask(SIG_SETMASK, &before, nullptr);
        std::vector<char*> words;
        for (const std::string& w : command) words.push_back(const_cast<char*>(w.c_str()));
        words.push_back(nullptr);
        execvp(words[0], words.data());
        std::fprintf(stderr, "hrr-launch: cannot run %s: %s\n", words[0], std::strerror(errno));
        _exit(127);
    }
    std::fprintf(stderr, "hrr-launch: started mpirun (pid %d): %s\n", int(mpirun), launch::shell_line(command).c_str());

    // What becomes of each signal: launch::SignalRelay; here only the waiting and the kill().
    launch::SignalRelay relay;
    // `why_mpirun`: what a signal sent to mpirun says of rank 0.
    auto carry_out = [&](const launch::RelayAction& action, std::optional<pid_t> rank0, const char* why_mpirun) {
        switch (action.to) {
            case launch::RelayAction::To::rank0:
                std::fprintf(stderr, "hrr-launch: %s to rank 0 (pid %d)\n", strsignal(action.signal), int(*rank0));
                kill(*rank0, action.signal);
                break;
            case launch::RelayAction::To::mpirun:
                std::fprintf(stderr, "hrr-launch: %s %s: to mpirun\n", strsignal(action.signal), why_mpirun);
                kill(mpirun, action.signal);
                break;
            case launch::RelayAction::To::dropped:
                std::fprintf(stderr, "hrr-launch: no hrr-gateway under mpirun: %s dropped\n", strsignal(action.signal));
                break;
        }
    };
    const timespec poll_pending{0, 100'000'000};
    while (true) {
        siginfo_t info;
        const int s = sigtimedwait(&relayed, &info, relay.pending() ? &poll_pending : nullptr);
        if (s == SIGCHLD || s < 0) {
            int status = 0;
            const pid_t ended = waitpid(mpirun, &status, WNOHANG);
            if (ended == mpirun) {
                const int code = exit_status_of(status);
                std::fprintf(stderr, "hrr-launch: mpirun exited with status %d\n", code);
                return code;
            }
            if (s == SIGCHLD) continue;
        } else if (const auto now_action = relay.on_signal(s, launch::SignalRelay::Clock::now())) {
            carry_out(*now_action, std::nullopt, "again, rank 0 has not stopped the job");
            continue;
        }
        if (!relay.pending()) continue;
        const auto rank0 = launch::find_descendant(mpirun, "hrr-gateway");
        if (const auto action = relay.poll(rank0.has_value(), launch::SignalRelay::Clock::now())) carry_out(*action, rank0, "and no hrr-gateway under mpirun");
    }
}
