#pragma once
// A display server of the test's own (Xvfb, one 1280×1024 monitor named "screen"), for the window tests:
// started on a free display number that Xvfb picks and reports through a pipe once it accepts clients
// (-displayfd: no sleeping, no fixed number that another test could hold), DISPLAY set to it, and stopped
// with the object. Talks to no network (-nolisten tcp).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hrr::test {

class Xvfb {
public:
    explicit Xvfb(const char* program = HRR_XVFB) {
        int fds[2];
        if (::pipe(fds) != 0) throw std::runtime_error("Xvfb: no pipe");
        pid_ = ::fork();
        if (pid_ < 0) throw std::runtime_error("Xvfb: no fork");
        if (pid_ == 0) {
            ::close(fds[0]);
            const int devnull = ::open("/dev/null", O_WRONLY);
            if (devnull >= 0) {
                ::dup2(devnull, 1);
                ::dup2(devnull, 2);
            }
            const std::string fd = std::to_string(fds[1]);
            ::execl(program, program, "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp", static_cast<char*>(nullptr));
            ::_exit(127);
        }
        ::close(fds[1]);
        std::string number;
        pollfd p{fds[0], POLLIN, 0};
        char c = 0;
        while (::poll(&p, 1, 15000) == 1 && ::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
        ::close(fds[0]);
        if (number.empty()) {
            stop();
            throw std::runtime_error(std::string("Xvfb (") + program + ") did not start within 15 s");
        }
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
        ::waitpid(pid_, nullptr, 0);
        pid_ = -1;
    }
    pid_t pid_ = -1;
    std::string display_;
};

}  // namespace hrr::test
