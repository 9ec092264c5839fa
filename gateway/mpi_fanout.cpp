#include "gateway/mpi_fanout.hpp"

#include <algorithm>

namespace hrr::gateway {

using namespace protocol::cluster;
using Clock = std::chrono::steady_clock;

MpiFanout::MpiFanout(const mpi::ClusterComms& comms, std::size_t queue_frames, std::size_t max_in_flight_per_node)
    : comms_(comms), max_in_flight_(max_in_flight_per_node) {
    for (int rank = 1; rank < comms.size(); ++rank) {
        nodes_.push_back(std::make_unique<Node>(Node{rank, NodeQueue(queue_frames), nullptr, 0, {}, {}}));
        nodes_.back()->counters.rank = rank;
        by_rank_[rank] = nodes_.back().get();
    }
}

MpiFanout::Bytes MpiFanout::encoded(const ClusterMessage& m) { return std::make_shared<const std::vector<std::uint8_t>>(encode(m)); }

void MpiFanout::frame_begins(std::uint64_t number, const protocol::FrameBegin& begin) {
    const Bytes views = encoded(FrameViews{number, begin});
    {
        std::lock_guard lock(mutex_);
        for (auto& n : nodes_) {
            n->frames.begin_frame(number);
            n->frames.push(views);
            n->tiles_in_frame = 0;
        }
    }
    work_.notify_one();
}

void MpiFanout::tile(std::uint64_t number, const protocol::Tile& tile, std::span<const int> ranks) {
    if (ranks.empty()) return;
    const Bytes bytes = encoded(FrameTile{number, tile});
    {
        std::lock_guard lock(mutex_);
        for (int rank : ranks) {
            const auto it = by_rank_.find(rank);
            if (it == by_rank_.end()) continue;
            it->second->frames.push(bytes);
            ++it->second->tiles_in_frame;
            ++it->second->counters.tiles_sent;
        }
    }
    work_.notify_one();
}

void MpiFanout::frame_ends(std::uint64_t number) {
    {
        std::lock_guard lock(mutex_);
        for (auto& n : nodes_) {
            n->frames.push(encoded(FrameMark{number, n->tiles_in_frame}));
            n->frames.end_frame();
        }
    }
    work_.notify_one();
}

void MpiFanout::frame_cut_off(std::uint64_t) {
    std::lock_guard lock(mutex_);
    for (auto& n : nodes_) n->frames.abandon_frame();
}

void MpiFanout::pose_tick(const PoseTick& tick) {
    const Bytes bytes = encoded(tick);
    {
        std::lock_guard lock(mutex_);
        for (auto& n : nodes_) n->tick = bytes;  // an older tick not yet sent is of no use any more
    }
    work_.notify_one();
}

void MpiFanout::stop() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    work_.notify_one();
}

std::vector<NodeCounters> MpiFanout::counters() const {
    std::lock_guard lock(mutex_);
    std::vector<NodeCounters> out;
    for (const auto& n : nodes_) {
        NodeCounters c = n->counters;
        c.frames_dropped = n->frames.frames_dropped();
        out.push_back(c);
    }
    return out;
}

// Under the lock: what may be handed to MPI now, control first, within each node's in-flight limit.
std::vector<MpiFanout::Send> MpiFanout::take_sendable(bool draining) {
    std::vector<Send> sends;
    for (auto& n : nodes_) {
        std::size_t budget = max_in_flight_ > n->in_flight.size() ? max_in_flight_ - n->in_flight.size() : 0;
        if (budget > 0 && n->tick && !draining) {
            sends.push_back({n.get(), std::move(n->tick), comms_.control(), false});
            n->tick = nullptr;
            --budget;
        }
        while (budget > 0) {
            auto m = n->frames.pop();
            if (!m) break;
            const bool is_mark = !(*m)->empty() && (**m)[0] == std::uint8_t(Kind::frame_mark);
            sends.push_back({n.get(), std::move(*m), comms_.frames(), is_mark});
            --budget;
        }
    }
    return sends;
}

// What the nodes say about themselves (about once a second each), on the control communicator.
bool MpiFanout::receive_reports() {
    bool any = false;
    while (true) {
        int found = 0;
        MPI_Message message;
        MPI_Status status;
        MPI_Improbe(MPI_ANY_SOURCE, mpi::message_tag, comms_.control(), &found, &message, &status);
        if (!found) return any;
        int count = 0;
        MPI_Get_count(&status, MPI_BYTE, &count);
        std::vector<std::uint8_t> bytes(std::size_t(std::clamp(count, 1, 4096)));  // a report is small: more is refused
        MPI_Mrecv(bytes.data(), int(bytes.size()), MPI_BYTE, &message, MPI_STATUS_IGNORE);
        any = true;
        if (count > 4096) continue;
        bytes.resize(std::size_t(count));
        auto decoded = decode(bytes);
        if (!decoded || !std::holds_alternative<NodeStats>(decoded.value())) continue;
        std::lock_guard lock(mutex_);
        if (const auto it = by_rank_.find(status.MPI_SOURCE); it != by_rank_.end())
            it->second->counters.reported = std::get<NodeStats>(decoded.value());
    }
}

bool MpiFanout::all_sent() const {
    return std::all_of(nodes_.begin(), nodes_.end(), [](const auto& n) { return n->in_flight.empty() && n->frames.bytes_waiting() == 0; });
}

void MpiFanout::run(std::chrono::milliseconds drain_limit) {
    mpi::IdleBackoff backoff;
    std::optional<Clock::time_point> drain_deadline;
    while (true) {
        std::vector<Send> sends;
        bool in_flight = false;
        {
            std::unique_lock lock(mutex_);
            if (stopping_ && !drain_deadline) drain_deadline = Clock::now() + drain_limit;
            if (stopping_ && (all_sent() || Clock::now() > *drain_deadline)) break;
            sends = take_sendable(stopping_);
            in_flight = std::any_of(nodes_.begin(), nodes_.end(), [](const auto& n) { return !n->in_flight.empty(); });
            // Nothing to send and nothing on its way: wait to be fed, looking for the nodes' reports now and then.
            if (sends.empty() && !in_flight && !stopping_) {
                work_.wait_for(lock, std::chrono::milliseconds(50));
                lock.unlock();
                receive_reports();
                continue;
            }
        }
        for (Send& s : sends) {
            MPI_Request request;
            MPI_Isend(s.bytes->data(), int(s.bytes->size()), MPI_BYTE, s.node->rank, mpi::message_tag, s.comm, &request);
            std::lock_guard lock(mutex_);
            s.node->counters.bytes_sent += s.bytes->size();
            s.node->counters.frames_sent += s.is_mark;
            s.node->in_flight.push_back({request, std::move(s.bytes)});
        }
        bool completed = false;
        {
            std::lock_guard lock(mutex_);
            for (auto& n : nodes_)
                std::erase_if(n->in_flight, [&](InFlight& f) {
                    int done = 0;
                    MPI_Test(&f.request, &done, MPI_STATUS_IGNORE);
                    completed = completed || done;
                    return done != 0;
                });
        }
        const bool reports = receive_reports();
        if (sends.empty() && !completed && !reports) {
            // Sends in flight: test them again soon, but wake at once for new work.
            std::unique_lock lock(mutex_);
            work_.wait_for(lock, backoff.next_wait());
        } else {
            backoff.busy();
        }
    }
    // Every node is told, after what it was sent; a node that no longer reads is not waited for beyond the limit.
    const Bytes stop = encoded(Stop{});
    std::vector<MPI_Request> stops;
    for (auto& n : nodes_) {
        MPI_Request r;
        MPI_Isend(stop->data(), int(stop->size()), MPI_BYTE, n->rank, mpi::message_tag, comms_.control(), &r);
        stops.push_back(r);
    }
    const auto give_up = Clock::now() + drain_limit;
    for (MPI_Request& r : stops) {
        int done = 0;
        while (!done && Clock::now() < give_up) {
            MPI_Test(&r, &done, MPI_STATUS_IGNORE);
            if (!done) backoff.idle();
        }
        if (!done) stuck_.push_back(r);
    }
    // Sends a stuck node never took: cancelled, so MPI_Finalize is not left waiting for them (their buffers stay ours).
    for (auto& n : nodes_)
        for (InFlight& f : n->in_flight) stuck_.push_back(f.request);
    for (MPI_Request& r : stuck_) {
        MPI_Cancel(&r);
        MPI_Request_free(&r);
    }
}

}  // namespace hrr::gateway
