#include "gateway/mpi_fanout.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace hrr::gateway {

using namespace protocol::cluster;
using Clock = std::chrono::steady_clock;

MpiFanout::MpiFanout(const mpi::ClusterComms& comms, std::size_t queue_frames, std::size_t max_in_flight_per_node)
    : comms_(comms), queue_frames_(std::max<std::size_t>(1, queue_frames)), max_in_flight_(max_in_flight_per_node), motion_(display_ranks(comms)) {
    for (int rank = 1; rank < comms.size(); ++rank) {
        nodes_.push_back(std::make_unique<Node>(Node{rank, NodeQueue(queue_frames_), nullptr, 0, {}, {}, {}, false, false}));
        nodes_.back()->counters.rank = rank;
        by_rank_[rank] = nodes_.back().get();
    }
}

std::vector<int> MpiFanout::display_ranks(const mpi::ClusterComms& comms) {
    std::vector<int> ranks;
    for (int rank = 1; rank < comms.size(); ++rank) ranks.push_back(rank);
    return ranks;
}

Outgoing MpiFanout::message(const ClusterMessage& m, bool is_mark) { return std::make_shared<const ClusterSend>(ClusterSend{encode(m), nullptr, {}, is_mark}); }

Outgoing MpiFanout::tile_message(std::uint64_t number, std::shared_ptr<const protocol::Tile> tile) {
    if (const auto in_place = tile_message_in_place(number, *tile)) return std::make_shared<const ClusterSend>(ClusterSend{{}, tile, *in_place, false});
    auto encoded = encode(FrameTile{number, *tile});
    return std::make_shared<const ClusterSend>(ClusterSend{std::move(encoded), std::move(tile), {}, false});
}

void MpiFanout::frame_begins(std::uint64_t number, const protocol::FrameBegin& begin, bool screen_views) {
    FrameViews views{number, begin, screen_views};
    feed([&] {
        continuity_.frame_begins(begin.views);
        // Every node is sent the same frames, or none: a frame one node lacks is one the nodes cannot agree
        // on, and nodes whose queues dropped different frames would meet on none (the screens would hold one
        // frame for as long as they fall behind). So where a node's queue is full, the new frame goes to no
        // node, counted as dropped for the full ones; the nodes that keep up wait no longer than they would
        // on the screens. Its tiles are still remembered: where it changed one that the next frame marks
        // UNCHANGED, that tile goes as this content; the rest the nodes hold from the last frame they got.
        refused_.reset();
        if (a_queue_is_full()) {
            refused_ = number;
            ++frames_refused_;
            continuity_.frame_refused();
            for (auto& n : nodes_) {
                n->frames.abandon_frame();  // a frame left open before this one will never end
                n->frames.count_refused(n->frames.frames_unsent() >= queue_frames_);
            }
            return;
        }
        // After frames that went to no node, this one's UNCHANGED tiles keep the pixels of the last one sent.
        if (last_sent_ && *last_sent_ + 1 < number) views.keeps_from = *last_sent_;
        const Outgoing encoded = message(views);  // under the lock, for keeps_from: a few hundred bytes
        for (auto& n : nodes_) {
            if (n->frames.begin_frame(number) > 0) continuity_.node_lost_frame(n->rank);
            n->frames.push(encoded);
            n->tiles_in_frame = 0;
        }
    });
}

void MpiFanout::tile(std::uint64_t number, std::shared_ptr<const protocol::Tile> tile, std::span<const int> ranks) {
    // A tile goes to its nodes as one message, its head put before its data here, outside the lock the MPI
    // thread takes; an UNCHANGED one as a second, of the content kept, to the nodes that do not hold that tile
    // from their frame before (rare: made under the lock, where the content kept is known, and a copy of the
    // kept pixels, whose room holds the head of the frame they first went with: after a node lost a frame,
    // a frame's worth at most).
    const Outgoing as_it_came = ranks.empty() ? nullptr : tile_message(number, tile);
    Outgoing as_kept;
    feed([&] {
        continuity_.remember(tile);
        if (refused_ == number) return;
        for (auto& n : nodes_) {
            if (std::find(ranks.begin(), ranks.end(), n->rank) == ranks.end()) {
                ++n->counters.tiles_left_out;
                continue;
            }
            const auto& given = continuity_.for_node(n->rank, tile);
            if (given != tile && !as_kept) as_kept = tile_message(number, given);
            n->frames.push(given == tile ? as_it_came : as_kept);
            ++n->tiles_in_frame;
            ++n->counters.tiles_sent;
            n->counters.tiles_resent += given != tile;
        }
    });
}

void MpiFanout::frame_ends(std::uint64_t number) {
    feed([&] {
        if (refused_ == number) {
            refused_.reset();
            continuity_.frame_ends();
            return;
        }
        for (auto& n : nodes_) {
            n->frames.push(message(FrameMark{number, n->tiles_in_frame}, true));
            n->frames.end_frame();
        }
        last_sent_ = number;
        continuity_.frame_ends();
    });
}

bool MpiFanout::a_queue_is_full() const {
    return std::any_of(nodes_.begin(), nodes_.end(), [&](const auto& n) { return n->frames.frames_unsent() >= queue_frames_; });
}

FrameSink::Intake MpiFanout::intake() const {
    std::lock_guard lock(mutex_);
    return {!a_queue_is_full(), frames_refused_};
}

void MpiFanout::frame_cut_off(std::uint64_t) {
    std::lock_guard lock(mutex_);
    for (auto& n : nodes_) n->frames.abandon_frame();
    continuity_.forget();
}

void MpiFanout::pose_tick(const PoseTick& tick) {
    const Outgoing bytes = message(tick);
    feed([&] {
        for (auto& n : nodes_) n->tick = bytes;  // an older tick not yet sent is of no use any more
    });
}

// Changes what waits to be sent, then wakes the MPI thread if it sleeps: while it polls, a notify would
// be a wasted system call on every tile.
template <class Change>
void MpiFanout::feed(Change&& change) {
    bool waiting = false;
    {
        std::lock_guard lock(mutex_);
        change();
        waiting = waiting_;
    }
    if (waiting) work_.notify_one();
}

void MpiFanout::wait_for_work(std::unique_lock<std::mutex>& lock, std::chrono::microseconds limit) {
    waiting_ = true;
    work_.wait_for(lock, limit);
    waiting_ = false;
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
        c.frames_withheld = n->frames.frames_withheld();
        c.queue_frames = n->frames.frames_waiting();
        c.queue_bytes = n->frames.bytes_waiting();
        out.push_back(c);
    }
    return out;
}

MpiFanout::InFlight MpiFanout::start_send(const Send& s) const {
    InFlight f{MPI_REQUEST_NULL, s.comm == comms_.control(), s.message};
    const auto bytes = s.message->bytes();
    // Ticks and frame marks in synchronous mode: done only once the node has taken them. MPI completes a small
    // message at once, whether the node reads or not, so a node that draws slower than the ticks come would
    // otherwise have every tick and every small frame queued in MPI, and fall behind without end; this way its
    // in-flight allowance holds, the newest tick replaces the one not yet sent, and its queue here drops frames.
    if (f.control || s.message->is_mark)
        MPI_Issend(bytes.data(), int(bytes.size()), MPI_BYTE, s.node->rank, mpi::message_tag, s.comm, &f.request);
    else
        MPI_Isend(bytes.data(), int(bytes.size()), MPI_BYTE, s.node->rank, mpi::message_tag, s.comm, &f.request);
    return f;
}

// Under the lock: what may be handed to MPI now, control first, within each node's in-flight limit.
void MpiFanout::take_sendable(std::vector<Send>& sends) {
    sends.clear();
    for (auto& n : nodes_) {
        // Ticks have their own allowance: a node whose frames are stuck in flight still gets its clock.
        const auto control = std::size_t(std::count_if(n->in_flight.begin(), n->in_flight.end(), [](const InFlight& f) { return f.control; }));
        if (control < max_control_in_flight && n->tick) {
            sends.push_back({n.get(), std::move(n->tick), comms_.control()});
            n->tick = nullptr;
        }
        const std::size_t frames_in_flight = n->in_flight.size() - control;
        std::size_t budget = max_in_flight_ > frames_in_flight ? max_in_flight_ - frames_in_flight : 0;
        while (budget > 0) {
            auto m = n->frames.pop();
            if (!m) break;
            sends.push_back({n.get(), std::move(*m), comms_.frames()});
            --budget;
        }
    }
    // Counted as they are handed to MPI, which follows at once, outside the lock.
    for (const Send& send : sends) {
        send.node->counters.bytes_sent += send.message->size();
        send.node->counters.frames_sent += send.message->is_mark;
    }
}

// What the nodes say about themselves (about once a second each), and their screens' images (every few
// seconds), on the control communicator.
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
        // Over the limit, the message is still taken off MPI (truncated, and refused), so it cannot block the rest.
        std::vector<std::uint8_t> bytes(std::size_t(std::clamp<std::int64_t>(count, 1, std::int64_t(max_cluster_message))));
        MPI_Mrecv(bytes.data(), int(bytes.size()), MPI_BYTE, &message, MPI_STATUS_IGNORE);
        any = true;
        if (std::size_t(count) > max_cluster_message) continue;
        bytes.resize(std::size_t(count));
        auto decoded = decode(bytes);
        if (!decoded) continue;
        std::lock_guard lock(mutex_);
        const auto it = by_rank_.find(status.MPI_SOURCE);
        if (it == by_rank_.end()) continue;
        it->second->reports = true;
        if (std::holds_alternative<Stop>(decoded.value())) {
            it->second->done = true;
            motion_.node_done(it->second->rank);
        }
        if (auto* swap = std::get_if<Swapped>(&decoded.value())) motion_.swapped(it->second->rank, swap->tick, SteadyClock::now());
        if (auto* stats = std::get_if<NodeStats>(&decoded.value())) {
            // A frame the node could not complete (a tile that did not decode there, say) is one it does not
            // hold: what follows goes whole to it, or it would refuse every frame after, each needing the one before.
            const auto& before = it->second->counters.reported;
            if (stats->frames_lost > (before ? before->frames_lost : 0)) continuity_.node_lost_frame(it->second->rank);
            it->second->counters.reported = *stats;
        }
        if (auto* image = std::get_if<ScreenImage>(&decoded.value())) {
            auto& images = it->second->screen_images;
            if (images.size() < max_screens_per_node || images.contains(image->screen))
                images[image->screen] = std::make_shared<const std::vector<std::uint8_t>>(std::move(image->png));
        }
    }
}

std::shared_ptr<const std::vector<std::uint8_t>> MpiFanout::screen_image(const std::string& screen) const {
    std::lock_guard lock(mutex_);
    for (const auto& n : nodes_)
        if (const auto it = n->screen_images.find(screen); it != n->screen_images.end()) return it->second;
    return nullptr;
}

bool MpiFanout::all_sent() const {
    return std::all_of(nodes_.begin(), nodes_.end(), [](const auto& n) { return n->in_flight.empty() && n->frames.bytes_waiting() == 0; });
}

void MpiFanout::run(std::chrono::milliseconds drain_limit) {
    mpi::IdleBackoff backoff;
    std::optional<Clock::time_point> drain_deadline;
    std::vector<Send> sends;
    for (std::uint64_t loop = 0;; ++loop) {
        bool in_flight = false;
        {
            std::unique_lock lock(mutex_);
            if (stopping_ && !drain_deadline) drain_deadline = Clock::now() + drain_limit;
            if (stopping_ && (all_sent() || Clock::now() > *drain_deadline)) break;
            take_sendable(sends);
            in_flight = std::any_of(nodes_.begin(), nodes_.end(), [](const auto& n) { return !n->in_flight.empty(); });
            // Nothing to send and nothing on its way: wait to be fed, looking for the nodes' reports now and then,
            // and every millisecond while a swap that ends a motion_to_photon_ms sample is due.
            if (sends.empty() && !in_flight && !stopping_) {
                wait_for_work(lock, motion_.waiting() ? std::chrono::milliseconds(1) : std::chrono::milliseconds(50));
                lock.unlock();
                receive_reports();
                continue;
            }
        }
        for (Send& s : sends) s.node->in_flight.push_back(start_send(s));
        bool completed = false;
        for (auto& n : nodes_)
            std::erase_if(n->in_flight, [&](InFlight& f) {
                int done = 0;
                MPI_Test(&f.request, &done, MPI_STATUS_IGNORE);
                completed = completed || done;
                return done != 0;
            });
        // Reports come about once a second a node: not worth a probe on every turn while frames flow, unless
        // a swap that ends a motion_to_photon_ms sample is due.
        const bool reports = (loop % 64 == 0 || motion_.waiting()) && receive_reports();
        if (sends.empty() && !completed && !reports) {
            // Sends in flight: test them again soon (at once while hot), but wake at once for new work.
            if (const auto wait = backoff.next_wait(); wait.count() > 0) {
                std::unique_lock lock(mutex_);
                wait_for_work(lock, wait);
            }
        } else {
            backoff.busy();
        }
    }
    // Every node is told, after what it was sent; a node that no longer reads is not waited for beyond the limit.
    const auto drained = Clock::now();
    const Outgoing stop = message(Stop{});
    std::vector<MPI_Request> stops;
    for (auto& n : nodes_) {
        MPI_Request r;
        MPI_Isend(stop->encoded.data(), int(stop->encoded.size()), MPI_BYTE, n->rank, mpi::message_tag, comms_.control(), &r);
        stops.push_back(r);
    }
    std::vector<MPI_Request> stuck;
    // The whole stop stays within CONFIG.md's 5 s: the drain, a second for the stops, 1.5 s for the nodes' last words.
    const auto give_up = Clock::now() + std::min<std::chrono::milliseconds>(drain_limit, std::chrono::seconds(1));
    for (MPI_Request& r : stops) {
        int done = 0;
        while (!done && Clock::now() < give_up) {
            MPI_Test(&r, &done, MPI_STATUS_IGNORE);
            if (!done) backoff.idle();
        }
        if (!done) stuck.push_back(r);
    }
    // A node that reports says when it is done: until then its last messages (a screen's image is large, and
    // waits for this end) are taken, so that no send of it is left open when MPI ends.
    const auto reporting_node_not_done = [&] {
        std::lock_guard lock(mutex_);
        return std::any_of(nodes_.begin(), nodes_.end(), [](const auto& n) { return n->reports && !n->done; });
    };
    const auto told = Clock::now();
    receive_reports();  // what came during the drain first (it is read only every 64 turns): a first report among it
    while (reporting_node_not_done() && Clock::now() < told + std::chrono::milliseconds(1500))
        if (!receive_reports()) backoff.idle();
    const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
    spdlog::info("fan-out stopped: queues drained in {:.0f} ms, every node told in {:.0f} ms, done {:.0f} ms later{}",
                 ms(drained - (drain_deadline ? *drain_deadline - drain_limit : drained)), ms(told - drained), ms(Clock::now() - told),
                 reporting_node_not_done() ? " (some node did not say it was done)" : "");
    // Sends a stuck node never took are cancelled, so MPI_Finalize is not left waiting for them. Open MPI
    // may not cancel a send, and may read its bytes until it ends: their buffers are kept for as long as
    // the process lives, past this object and MPI_Finalize, on purpose.
    static auto* const kept_for_mpi = new std::vector<Outgoing>;
    if (!stuck.empty()) kept_for_mpi->push_back(stop);
    for (auto& n : nodes_)
        for (InFlight& f : n->in_flight) {
            stuck.push_back(f.request);
            kept_for_mpi->push_back(std::move(f.message));
        }
    for (MPI_Request& r : stuck) {
        if (r == MPI_REQUEST_NULL) continue;
        MPI_Cancel(&r);
        MPI_Request_free(&r);
    }
}

}  // namespace hrr::gateway
