#pragma once
// Finding a process among another's descendants, from /proc: hrr-launch
// relays its signals to world rank 0 (hrr-gateway), which mpirun started,
// because a signal to mpirun itself has Open MPI kill every rank after 1 s
// (CONFIG.md §1).

#include <sys/types.h>

#include <optional>
#include <string_view>

namespace hrr::launch {

// The lowest pid under `ancestor` (children, their children, …) whose name (/proc/<pid>/comm) is `name`.
std::optional<pid_t> find_descendant(pid_t ancestor, std::string_view name);

}  // namespace hrr::launch
