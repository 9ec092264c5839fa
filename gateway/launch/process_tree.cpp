#include "gateway/launch/process_tree.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace hrr::launch {

namespace {

struct ProcessInfo {
    pid_t parent = 0;
    std::string name;
};

std::optional<ProcessInfo> read_process(const std::filesystem::path& dir) {
    std::ifstream stat(dir / "stat");
    std::string text;
    if (!std::getline(stat, text)) return std::nullopt;
    // "pid (name) state ppid …": the name may hold spaces and parentheses, so read after the last ')'.
    const auto close = text.rfind(')');
    if (close == std::string::npos) return std::nullopt;
    std::istringstream rest(text.substr(close + 1));
    std::string state;
    ProcessInfo info;
    if (!(rest >> state >> info.parent)) return std::nullopt;
    std::ifstream comm(dir / "comm");
    std::getline(comm, info.name);
    return info;
}

}  // namespace

std::optional<pid_t> find_descendant(pid_t ancestor, std::string_view name) {
    std::map<pid_t, ProcessInfo> processes;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
        const std::string pid = entry.path().filename().string();
        if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
        if (auto info = read_process(entry.path())) processes.emplace(pid_t(std::stol(pid)), std::move(*info));
    }
    for (const auto& [pid, info] : processes) {
        if (info.name != name) continue;
        // Up the parents, at most as many steps as there are processes (a loop cannot hold us).
        pid_t up = info.parent;
        for (std::size_t steps = 0; up > 1 && steps < processes.size(); ++steps) {
            if (up == ancestor) return pid;
            const auto it = processes.find(up);
            if (it == processes.end()) break;
            up = it->second.parent;
        }
    }
    return std::nullopt;
}

}  // namespace hrr::launch
