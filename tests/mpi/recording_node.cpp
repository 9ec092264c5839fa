// A stand-in display node for the gateway's MPI job tests: it receives what
// the gateway sends until told to stop, checks that every frame it got a
// mark for arrived whole, and prints one summary line.
#include <cstdio>
#include <map>

#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receive/receiver.hpp"

using namespace hrr;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
    mpi::MpiRuntime runtime(&argc, &argv);
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    displaynode::Receiver receiver(comms);
    std::map<std::uint64_t, std::uint32_t> tiles_of;
    std::uint64_t frames = 0, whole = 0, ticks = 0, errors = 0;
    bool stopped = false;
    for (const auto give_up = std::chrono::steady_clock::now() + 120s; !stopped && std::chrono::steady_clock::now() < give_up;) {
        auto got = receiver.receive(200ms);
        if (std::holds_alternative<protocol::ProtocolError>(got)) ++errors;
        auto* m = std::get_if<protocol::cluster::ClusterMessage>(&got);
        if (!m) continue;
        if (std::holds_alternative<protocol::cluster::Stop>(*m)) stopped = true;
        // A frame's views begin it, again after the link cut it off: what came of it before is gone.
        if (auto* v = std::get_if<protocol::cluster::FrameViews>(m)) tiles_of[v->frame] = 0;
        if (auto* t = std::get_if<protocol::cluster::FrameTile>(m)) ++tiles_of[t->frame];
        if (auto* k = std::get_if<protocol::cluster::FrameMark>(m)) {
            ++frames;
            whole += tiles_of[k->frame] == k->tiles;
        }
        if (std::holds_alternative<protocol::cluster::PoseTick>(*m)) ++ticks;
    }
    std::printf("node %d: frames %llu whole %llu ticks %llu errors %llu stopped %d\n", comms.rank(), (unsigned long long)frames,
                (unsigned long long)whole, (unsigned long long)ticks, (unsigned long long)errors, int(stopped));
    std::fflush(stdout);
    return stopped && errors == 0 && whole == frames ? 0 : 1;
}
