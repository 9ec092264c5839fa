#pragma once
// A display node's side of its link to the gateway, as the agent sees it: the next message (frames, pose
// ticks, Stop), its figures back, and its screens' images for the status page. Behind this interface:
// MPI in the job (mpi_node_link.hpp), and a queue in one process for the agent's tests.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "common/image/image.hpp"
#include "protocol/cluster_messages.hpp"
#include "protocol/error.hpp"

namespace hrr::displaynode {

struct NoMessage {};  // the wait passed with nothing from the gateway
using Received = std::variant<NoMessage, protocol::cluster::ClusterMessage, protocol::ProtocolError>;

// A screen's presented image, for the status page.
struct ScreenShot {
    std::string screen;
    Image<Rgba8> image;
};

class NodeLink {
public:
    virtual ~NodeLink() = default;
    // The next message from the gateway, waiting at most `wait`.
    virtual Received receive(std::chrono::milliseconds wait) = 0;
    // This node's figures, to the gateway's /status (small: never waits on the gateway).
    virtual void report(const protocol::cluster::NodeStats& stats) = 0;
    // A swap that showed motion, at once (the end of the gateway's motion_to_photon_ms; small, never waits).
    virtual void swapped(const protocol::cluster::Swapped& swap) = 0;
    // Whether a round of screen images would be taken now; then offer() takes copies of the screens.
    virtual bool wants_images(std::chrono::steady_clock::time_point now) const = 0;
    virtual void offer_images(std::vector<ScreenShot> shots, std::chrono::steady_clock::time_point now) = 0;
    // Moves what is on its way on; often, from the agent's thread.
    virtual void poll() = 0;
    // Stop came: what is on its way completes (within a bound), then the gateway is told this node is done.
    virtual void finish() = 0;
};

// For tests: messages queued by the test (at most `capacity`: a full queue refuses more), figures and
// images kept for it to look at (the newest `capacity` of each).
class InProcessNodeLink final : public NodeLink {
public:
    explicit InProcessNodeLink(std::size_t capacity = 4096, std::chrono::milliseconds image_interval = std::chrono::seconds(2))
        : capacity_(capacity), image_interval_(image_interval) {}
    // False, and nothing queued, when the queue is full.
    bool deliver(protocol::cluster::ClusterMessage message);

    Received receive(std::chrono::milliseconds wait) override;
    void report(const protocol::cluster::NodeStats& stats) override;
    void swapped(const protocol::cluster::Swapped& swap) override;
    bool wants_images(std::chrono::steady_clock::time_point now) const override;
    void offer_images(std::vector<ScreenShot> shots, std::chrono::steady_clock::time_point now) override;
    void poll() override {}
    void finish() override { finished_ = true; }

    const std::deque<protocol::cluster::NodeStats>& reports() const { return reports_; }
    const std::deque<protocol::cluster::Swapped>& swaps() const { return swaps_; }
    const std::deque<std::vector<ScreenShot>>& image_rounds() const { return image_rounds_; }
    bool finished() const { return finished_; }
    std::size_t waiting() const { return inbox_.size(); }

private:
    std::size_t capacity_;
    std::chrono::milliseconds image_interval_;
    std::deque<Received> inbox_;
    std::deque<protocol::cluster::NodeStats> reports_;
    std::deque<protocol::cluster::Swapped> swaps_;
    std::deque<std::vector<ScreenShot>> image_rounds_;
    std::optional<std::chrono::steady_clock::time_point> last_images_;
    bool finished_ = false;
};

}  // namespace hrr::displaynode
