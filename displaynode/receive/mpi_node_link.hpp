#pragma once
// The agent's link to the gateway over MPI (DESIGN.md): the Receiver's messages, figures sent on the
// control communicator, the screens' images by the ScreenImageSender.

#include "common/mpi/cluster_comms.hpp"
#include "displaynode/receive/node_link.hpp"
#include "displaynode/receive/receiver.hpp"
#include "displaynode/receive/screen_image_sender.hpp"

namespace hrr::displaynode {

class MpiNodeLink final : public NodeLink {
public:
    explicit MpiNodeLink(const mpi::ClusterComms& comms) : comms_(comms), receiver_(comms), images_(comms) {}
    // Called on the node's MPI thread only, as every call here.
    Received receive(std::chrono::milliseconds wait) override { return receiver_.receive(wait); }
    void report(const protocol::cluster::NodeStats& stats) override;
    void swapped(const protocol::cluster::Swapped& swap) override;
    bool wants_images(std::chrono::steady_clock::time_point now) const override { return images_.wants(now); }
    void offer_images(std::vector<ScreenShot> shots, std::chrono::steady_clock::time_point now) override {
        images_.offer(std::move(shots), now);
    }
    void poll() override { images_.poll(); }
    void finish() override { images_.finish(); }

private:
    void send_control(const protocol::cluster::ClusterMessage& message);
    const mpi::ClusterComms& comms_;
    Receiver receiver_;
    ScreenImageSender images_;
};

}  // namespace hrr::displaynode
