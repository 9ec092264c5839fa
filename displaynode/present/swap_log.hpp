#pragma once
// display.swap_log (CONFIG.md §5): one CSV line per swap of this rank after
// the literal header `swap,tick,frame_id,timestep,presented_ns`; past 64 MiB
// the file is renamed to `<name>.1` and started again, so a week-long run
// cannot fill the disk.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace hrr::displaynode {

class SwapLog {
public:
    // `path_pattern` with "{rank}" replaced by the rank. Throws std::runtime_error when it cannot be opened.
    SwapLog(const std::string& path_pattern, int rank, std::uint64_t rotate_bytes = 64ull << 20);
    ~SwapLog();
    SwapLog(const SwapLog&) = delete;
    SwapLog& operator=(const SwapLog&) = delete;

    // frame 0: no remote frame yet.
    void swapped(std::uint64_t swap, std::uint64_t tick, std::uint64_t frame, std::int32_t timestep, std::uint64_t presented_ns);
    const std::filesystem::path& path() const { return path_; }

private:
    void open();
    std::filesystem::path path_;
    std::uint64_t rotate_bytes_;
    std::uint64_t written_ = 0;
    std::FILE* file_ = nullptr;
};

}  // namespace hrr::displaynode
