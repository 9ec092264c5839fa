#include "gateway/launch/mpirun_command.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>
#include <map>

#include "common/memory/huge_pages.hpp"

namespace hrr::launch {

std::vector<std::string> mpirun_command(const config::ClusterConfig& config, const LaunchOptions& o) {
    std::vector<std::string> argv{o.mpirun};
    if (o.as_root) argv.push_back("--allow-run-as-root");
    // The nodes' reprojection and the gateway's decoding use threads of their own: no rank is bound to a core.
    argv.insert(argv.end(), {"--bind-to", "none"});
    const std::string config_file = o.config_file.string();
    // -x is an app context's own (Open MPI 4.1 gives it to the context it is in, not the job): each carries it.
    const std::string tunables = "GLIBC_TUNABLES=" + memory::tunables_with_huge_pages(o.glibc_tunables);
    const auto program = [&](const std::string& binary) {
        std::vector<std::string> words{"-x", tunables, binary, "--config", config_file};
        words.insert(words.end(), o.gateway_args.begin(), o.gateway_args.end());
        return words;
    };
    std::vector<config::NodeConfig> nodes = config.nodes;
    std::sort(nodes.begin(), nodes.end(), [](const auto& a, const auto& b) { return a.rank < b.rank; });
    if (o.local) {
        argv.push_back("--oversubscribe");
        argv.insert(argv.end(), {"-n", "1"});
        const auto gateway = program(o.gateway);
        argv.insert(argv.end(), gateway.begin(), gateway.end());
        argv.insert(argv.end(), {":", "-n", std::to_string(nodes.size())});
        const auto node = program(o.displaynode);
        argv.insert(argv.end(), node.begin(), node.end());
        return argv;
    }
    // One app context a rank, each pinned to its host; a host that runs several ranks offers a slot for each.
    const auto host_of = [](const config::NodeConfig& n) { return n.host.empty() ? std::string("localhost") : n.host; };
    std::map<std::string, int> slots{{"localhost", 1}};
    for (const auto& n : nodes) ++slots[host_of(n)];
    const auto context = [&](const std::string& host, const std::vector<std::string>& words) {
        argv.insert(argv.end(), {"--host", host + ":" + std::to_string(slots[host]), "-n", "1"});
        argv.insert(argv.end(), words.begin(), words.end());
    };
    context("localhost", program(o.gateway));
    for (const auto& n : nodes) {
        argv.push_back(":");
        context(host_of(n), program(o.displaynode));
    }
    return argv;
}

std::string shell_line(const std::vector<std::string>& argv) {
    std::string line;
    for (const std::string& word : argv) {
        if (!line.empty()) line += ' ';
        const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || std::string_view("-_./:=,+@%").find(c) != std::string_view::npos;
        });
        if (plain) {
            line += word;
            continue;
        }
        line += '\'';
        for (char c : word) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
        line += '\'';
    }
    return line;
}

}  // namespace hrr::launch
