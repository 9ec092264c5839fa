#include "displaynode/receive/screen_image_sender.hpp"

#include <spdlog/spdlog.h>

#include "common/image/png_writer.hpp"
#include "protocol/cluster_messages.hpp"

namespace hrr::displaynode {

namespace cluster = protocol::cluster;
using Clock = std::chrono::steady_clock;

ScreenImageSender::ScreenImageSender(const mpi::ClusterComms& comms, std::chrono::milliseconds interval)
    : comms_(comms), interval_(interval), last_round_(Clock::now()) {}

ScreenImageSender::~ScreenImageSender() {
    if (encoding_.valid()) encoding_.wait();
    if (!requests_.empty()) {
        // finish() was not called, or gave up: MPI may still read these bytes, so they are kept.
        static auto* const kept_for_mpi = new std::vector<std::vector<std::uint8_t>>;
        for (auto& bytes : sending_) kept_for_mpi->push_back(std::move(bytes));
        for (MPI_Request& r : requests_)
            if (r != MPI_REQUEST_NULL) MPI_Request_free(&r);
    }
}

bool ScreenImageSender::wants(Clock::time_point now) const {
    return !finished_ && !encoding_.valid() && requests_.empty() && now - last_round_ >= interval_;
}

void ScreenImageSender::offer(std::vector<ScreenShot> shots, Clock::time_point now) {
    if (!wants(now)) return;
    last_round_ = now;
    const auto rank = std::uint32_t(comms_.rank());
    encoding_ = std::async(std::launch::async, [rank, shots = std::move(shots)] {
        std::vector<std::vector<std::uint8_t>> messages;
        for (const ScreenShot& s : shots) {
            try {
                // zlib level 1: a few times faster than the default, and these images are looked at, not kept.
                messages.push_back(cluster::encode(cluster::ScreenImage{rank, s.screen, encode_png(s.image.view(), 1)}));
            } catch (const std::exception& e) {
                spdlog::warn("rank {}: screen {}: no image for the status page: {}", rank, s.screen, e.what());
            }
        }
        return messages;
    });
}

void ScreenImageSender::poll() {
    if (!requests_.empty()) {
        int done = 0;
        MPI_Testall(int(requests_.size()), requests_.data(), &done, MPI_STATUSES_IGNORE);
        if (!done) return;
        requests_.clear();
        sending_.clear();
    }
    if (!encoding_.valid() || encoding_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
    sending_ = encoding_.get();
    for (const auto& bytes : sending_) {
        MPI_Request r;
        MPI_Isend(bytes.data(), int(bytes.size()), MPI_BYTE, mpi::gateway_rank, mpi::message_tag, comms_.control(), &r);
        requests_.push_back(r);
    }
}

void ScreenImageSender::finish(std::chrono::milliseconds limit) {
    if (finished_) return;
    finished_ = true;
    const auto give_up = Clock::now() + limit;
    mpi::IdleBackoff backoff;
    while ((encoding_.valid() || !requests_.empty()) && Clock::now() < give_up) {
        poll();
        backoff.idle();
    }
    if (encoding_.valid() || !requests_.empty()) {
        spdlog::warn("rank {}: the gateway did not take this node's last screen images", comms_.rank());
        return;  // no "done": the gateway stops waiting for this node at its own limit
    }
    spdlog::debug("rank {}: last screen images taken in {:.0f} ms", comms_.rank(), std::chrono::duration<double, std::milli>(Clock::now() - (give_up - limit)).count());
    const auto done = cluster::encode(cluster::Stop{});
    MPI_Send(done.data(), int(done.size()), MPI_BYTE, mpi::gateway_rank, mpi::message_tag, comms_.control());  // small: MPI buffers it
}

}  // namespace hrr::displaynode
