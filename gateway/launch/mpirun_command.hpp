#pragma once
// The display cluster's one Open MPI job as CONFIG.md §1 writes it, built from
// the config: world rank 0 `hrr-gateway` on this (the head) node, then one
// `hrr-displaynode` per nodes[] entry in rank order, each on its
// nodes[].host (this node when it has none). Every rank has glibc's malloc ask
// for transparent huge pages (common/memory/huge_pages.hpp: the fan-out's MPI
// copies pin each page of the tiles). Pure: config in, argv out.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/config/cluster_config.hpp"

namespace hrr::launch {

struct LaunchOptions {
    std::filesystem::path config_file;  // as every rank reads it: absolute
    bool local = false;                 // every rank on this machine, --oversubscribe
    bool as_root = false;               // Open MPI refuses root without --allow-run-as-root
    std::string mpirun = "mpirun";
    std::string gateway = "hrr-gateway";
    std::string displaynode = "hrr-displaynode";
    std::vector<std::string> gateway_args;  // e.g. --log-level debug, passed to every rank
    std::optional<std::string> glibc_tunables;  // the launcher's own GLIBC_TUNABLES, kept for the ranks
};

std::vector<std::string> mpirun_command(const config::ClusterConfig& config, const LaunchOptions& options);

// The command as a POSIX shell would read it back: each word quoted where it needs to be.
std::string shell_line(const std::vector<std::string>& argv);

}  // namespace hrr::launch
