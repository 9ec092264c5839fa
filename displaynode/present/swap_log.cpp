#include "displaynode/present/swap_log.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace hrr::displaynode {

namespace {
constexpr const char* header = "swap,tick,frame_id,timestep,presented_ns\n";

std::string with_rank(std::string pattern, int rank) {
    for (auto at = pattern.find("{rank}"); at != std::string::npos; at = pattern.find("{rank}")) pattern.replace(at, 6, std::to_string(rank));
    return pattern;
}
}  // namespace

SwapLog::SwapLog(const std::string& path_pattern, int rank, std::uint64_t rotate_bytes)
    : path_(with_rank(path_pattern, rank)), rotate_bytes_(rotate_bytes) {
    open();
}

SwapLog::~SwapLog() {
    if (file_) std::fclose(file_);
}

void SwapLog::open() {
    if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
    file_ = std::fopen(path_.c_str(), "w");
    if (!file_) throw std::runtime_error("swap log " + path_.string() + ": " + std::strerror(errno));
    written_ = std::uint64_t(std::fputs(header, file_) >= 0 ? std::strlen(header) : 0);
}

void SwapLog::swapped(std::uint64_t swap, std::uint64_t tick, std::uint64_t frame, std::int32_t timestep, std::uint64_t presented_ns) {
    if (written_ >= rotate_bytes_) {
        std::fclose(file_);
        file_ = nullptr;
        std::filesystem::rename(path_, path_.string() + ".1");
        open();
    }
    const int n = std::fprintf(file_, "%llu,%llu,%llu,%d,%llu\n", (unsigned long long)swap, (unsigned long long)tick, (unsigned long long)frame,
                               int(timestep), (unsigned long long)presented_ns);
    if (n > 0) written_ += std::uint64_t(n);
    std::fflush(file_);
}

}  // namespace hrr::displaynode
