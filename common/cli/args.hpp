#pragma once
// Walks a command line flag by flag, so every program reports a missing or
// malformed value the same way: "--threads zero is not a number in 1..1024".

#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hrr {

class Args {
public:
    Args(int argc, char** argv, int first = 1) : argc_(argc), argv_(argv), next_(first) {}

    // Moves to the next argument; false when there is none.
    bool next() {
        if (next_ >= argc_) return false;
        flag_ = argv_[next_++];
        return true;
    }
    const std::string& flag() const { return flag_; }

    std::string value() {
        if (next_ >= argc_) throw std::invalid_argument(flag_ + " needs a value");
        return argv_[next_++];
    }
    int integer(int low, int high) { return static_cast<int>(integer64(low, high)); }
    long long integer64(long long low, long long high) {
        const std::string v = value();
        char* end = nullptr;
        errno = 0;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || errno == ERANGE || n < low || n > high)
            throw std::invalid_argument(flag_ + " " + v + " is not a number in " + std::to_string(low) + ".." + std::to_string(high));
        return n;
    }
    double real() {
        const std::string v = value();
        char* end = nullptr;
        const double d = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0') throw std::invalid_argument(flag_ + " " + v + " is not a number");
        return d;
    }

private:
    int argc_;
    char** argv_;
    int next_;
    std::string flag_;
};

}  // namespace hrr
