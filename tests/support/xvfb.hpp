#pragma once
// A display server of the test's own (Xvfb, one 1280×1024 monitor named "screen"), for the window tests:
// started on a free display number that Xvfb picks and reports through a pipe once it accepts clients
// (-displayfd: no sleeping, no fixed number that another test could hold), DISPLAY set to it, and stopped
// with the object; it dies with the test process too (PR_SET_PDEATHSIG), so a test killed by its timeout
// leaves none behind. Talks to no network (-nolisten tcp). It does not reset when its last client goes
// (-noreset): a test that closes its windows and opens new ones would otherwise find it mid-reset, with no
// display to open, whenever the machine is slow. Where it does not start, its own words say why.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hrr::test {

class Xvfb {
public:
    explicit Xvfb(const char* program = HRR_XVFB) {
        int fds[2];
        if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("Xvfb: no pipe");
        // Everything the child needs, made before fork (only async-signal-safe calls after it).
        const std::string fd = std::to_string(fds[1]);
        const std::string log = "/tmp/hrr-xvfb-" + std::to_string(::getpid()) + ".log";
        const pid_t parent = ::getpid();
        pid_ = ::fork();
        if (pid_ < 0) throw std::runtime_error("Xvfb: no fork");
        if (pid_ == 0) {
            ::prctl(PR_SET_PDEATHSIG, SIGTERM);
            if (::getppid() != parent) ::_exit(1);  // the test is gone already
            ::fcntl(fds[1], F_SETFD, 0);            // the one descriptor Xvfb is to keep
            const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
            if (out >= 0) {
                ::dup2(out, 1);
                ::dup2(out, 2);
            }
            ::execl(program, program, "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp", "-noreset", static_cast<char*>(nullptr));
            ::_exit(127);
        }
        ::close(fds[1]);
        std::string number;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
        for (char c = 0; c != '\n';) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
            pollfd p{fds[0], POLLIN, 0};
            const int ready = left > 0 ? ::poll(&p, 1, int(left)) : 0;
            if (ready < 0 && errno == EINTR) continue;
            if (ready != 1) break;
            const ssize_t got = ::read(fds[0], &c, 1);
            if (got < 0 && errno == EINTR) continue;
            if (got != 1) break;
            if (c >= '0' && c <= '9') number += c;
            else if (c != '\n') break;
        }
        ::close(fds[0]);
        if (number.empty()) {
            stop();
            std::ostringstream said;
            said << std::ifstream(log).rdbuf();
            throw std::runtime_error(std::string("Xvfb (") + program + ") did not start within 15 s: " + said.str());
        }
        ::unlink(log.c_str());
        display_ = ":" + number;
        ::setenv("DISPLAY", display_.c_str(), 1);
    }
    ~Xvfb() { stop(); }
    Xvfb(const Xvfb&) = delete;
    Xvfb& operator=(const Xvfb&) = delete;
    const std::string& display() const { return display_; }

private:
    void stop() {
        if (pid_ <= 0) return;
        ::kill(pid_, SIGTERM);
        // A few seconds to go, then no choice.
        for (int waited = 0; waited < 300; ++waited) {
            const pid_t r = ::waitpid(pid_, nullptr, WNOHANG);
            if (r == pid_ || (r < 0 && errno != EINTR)) {
                pid_ = -1;
                return;
            }
            ::usleep(10'000);
        }
        ::kill(pid_, SIGKILL);
        while (::waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
        }
        pid_ = -1;
    }
    pid_t pid_ = -1;
    std::string display_;
};

}  // namespace hrr::test
