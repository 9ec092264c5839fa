#pragma once
// Each screen's last presented image, to the gateway every few seconds, for
// its status endpoint (CONFIG.md §5: GET /snapshot/<screen>.png and the live
// page's thumbnails). PNG encoding runs on a thread of its own, never in the
// local frame loop; the MPI send is non-blocking, from the node's MPI thread,
// and one round at a time: a gateway that does not take images holds back the
// next round, never the node.
//
// At the end, finish() lets the round in flight complete (the gateway takes
// the nodes' messages until each says it is done, cluster::Stop) and then says
// done, so that no send is left open when MPI ends.

#include <chrono>
#include <future>
#include <string>
#include <vector>

#include "common/image/image.hpp"
#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receive/node_link.hpp"

namespace hrr::displaynode {

class ScreenImageSender {
public:
    ScreenImageSender(const mpi::ClusterComms& comms, std::chrono::milliseconds interval = std::chrono::seconds(2));
    ~ScreenImageSender();
    ScreenImageSender(const ScreenImageSender&) = delete;
    ScreenImageSender& operator=(const ScreenImageSender&) = delete;

    // Whether a new round would be taken now (call offer() with copies of the screens then).
    bool wants(std::chrono::steady_clock::time_point now) const;
    void offer(std::vector<ScreenShot> shots, std::chrono::steady_clock::time_point now);
    // Moves the round on: encoded images go to MPI, finished sends are released. Often, on the MPI thread.
    void poll();
    // The round in flight completes (at most `limit`), then the gateway is told this node is done.
    void finish(std::chrono::milliseconds limit = std::chrono::milliseconds(1200));

private:
    const mpi::ClusterComms& comms_;
    std::chrono::milliseconds interval_;
    std::chrono::steady_clock::time_point last_round_;
    std::future<std::vector<std::vector<std::uint8_t>>> encoding_;  // the round's messages
    std::vector<std::vector<std::uint8_t>> sending_;
    std::vector<MPI_Request> requests_;
    bool finished_ = false;
};

}  // namespace hrr::displaynode
