// The gateway's fan-out over real MPI ranks (mpirun -np 5: the gateway and
// the tests' 4-screen CAVE): every tile reaches exactly the nodes the router
// names, every node gets every frame's views and a mark with its own tile
// count, and a node that stalls holds every node's frames back (all get the
// same whole frames: dropped for it, withheld for the others); the frames sent
// before Stop reach a node before it.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <cmath>
#include <mpi.h>

#include <map>
#include <set>
#include <string>
#include <thread>

#include "displaynode/receive/receiver.hpp"
#include "gateway/mpi_fanout.hpp"
#include "gateway/router.hpp"
#include "common/math/camera.hpp"
#include "views/view_planner.hpp"
#include "tests/support/cave_config.hpp"

using namespace hrr;
using namespace hrr::gateway;
using namespace hrr::views;
using namespace hrr::protocol;
using namespace std::chrono_literals;

namespace {

int world_rank = 0, world_size = 1;
constexpr int report_tag = 77;

std::uint64_t key(std::uint64_t frame, const Tile& t) {
    return frame * 10'000'000'000ull + std::uint64_t(t.layer) * 1'000'000'000ull + t.view_id * 10'000'000ull + t.y * 10'000ull + t.x;
}

// What one node received, as it reports it back to rank 0.
struct NodeReport {
    std::set<std::uint64_t> tiles;
    std::map<std::uint64_t, std::uint32_t> marks;  // frame → tiles the mark says
    std::map<std::uint64_t, std::uint64_t> views;  // frame → the frame its UNCHANGED tiles keep (FrameViews)
    std::set<std::uint64_t> unchanged;  // of `tiles`: those that came as the UNCHANGED flag
    std::uint64_t ticks = 0;
};

std::vector<std::uint64_t> serialise(const NodeReport& r) {
    std::vector<std::uint64_t> out{r.tiles.size()};
    out.insert(out.end(), r.tiles.begin(), r.tiles.end());
    out.push_back(r.marks.size());
    for (auto [frame, tiles] : r.marks) out.insert(out.end(), {frame, tiles});
    out.push_back(r.views.size());
    for (auto [frame, keeps] : r.views) out.insert(out.end(), {frame, keeps});
    out.push_back(r.unchanged.size());
    out.insert(out.end(), r.unchanged.begin(), r.unchanged.end());
    out.push_back(r.ticks);
    return out;
}

NodeReport deserialise(const std::vector<std::uint64_t>& in) {
    NodeReport r;
    std::size_t i = 0;
    for (std::uint64_t n = in[i++]; n > 0; --n) r.tiles.insert(in[i++]);
    for (std::uint64_t n = in[i++]; n > 0; --n, i += 2) r.marks[in[i]] = std::uint32_t(in[i + 1]);
    for (std::uint64_t n = in[i++]; n > 0; --n, i += 2) r.views[in[i]] = in[i + 1];
    for (std::uint64_t n = in[i++]; n > 0; --n) r.unchanged.insert(in[i++]);
    r.ticks = in[i];
    return r;
}

// A stalled node reads nothing but its pose ticks until the gateway has fed frame `frame` (its tick):
// by then every earlier frame was queued, dropped or is in flight, however slow the machine.
void stall_until_frame_fed(const mpi::ClusterComms& comms, std::uint64_t frame) {
    mpi::IdleBackoff backoff;
    for (const auto give_up = std::chrono::steady_clock::now() + 30s; std::chrono::steady_clock::now() < give_up;) {
        int found = 0;
        MPI_Message message;
        MPI_Status status;
        MPI_Improbe(mpi::gateway_rank, mpi::message_tag, comms.control(), &found, &message, &status);
        if (!found) {
            backoff.idle();
            continue;
        }
        int count = 0;
        MPI_Get_count(&status, MPI_BYTE, &count);
        std::vector<std::uint8_t> bytes(static_cast<std::size_t>(count));
        MPI_Mrecv(bytes.data(), count, MPI_BYTE, &message, MPI_STATUS_IGNORE);
        const auto m = cluster::decode(bytes);
        if (m && std::holds_alternative<cluster::PoseTick>(m.value()) && std::get<cluster::PoseTick>(m.value()).tick >= frame) return;
        backoff.busy();
    }
    ADD_FAILURE() << "rank " << comms.rank() << ": the gateway never fed frame " << frame;
}

// A display node of the test: receives until Stop, then reports to rank 0. With `stall_until`, it
// first reads nothing of its frames until that frame was fed. With `fails`, it tells the gateway, as a
// node's stats do, that it could not complete that frame once its mark came.
void run_node(const mpi::ClusterComms& comms, std::uint64_t stall_until = 0, std::uint64_t fails = 0) {
    if (stall_until > 0) stall_until_frame_fed(comms, stall_until);
    displaynode::Receiver receiver(comms);
    NodeReport report;
    for (const auto give_up = std::chrono::steady_clock::now() + 30s; std::chrono::steady_clock::now() < give_up;) {
        auto got = receiver.receive(100ms);
        if (auto* error = std::get_if<ProtocolError>(&got)) ADD_FAILURE() << "rank " << comms.rank() << ": " << error->text;
        auto* m = std::get_if<cluster::ClusterMessage>(&got);
        if (!m) continue;
        if (std::holds_alternative<cluster::Stop>(*m)) break;
        if (auto* v = std::get_if<cluster::FrameViews>(m)) report.views[v->frame] = v->keeps_from != 0 ? v->keeps_from : v->frame - 1;
        if (auto* t = std::get_if<cluster::FrameTile>(m)) {
            report.tiles.insert(key(t->frame, t->tile));
            if (t->tile.tile_flags & tile_flag::unchanged) report.unchanged.insert(key(t->frame, t->tile));
            // Its own pixels (colour_tile's pattern), not another tile's: the head in its room was its own.
            const auto expected = std::uint8_t(t->tile.view_id * 16 + t->tile.x / t->tile.w);
            if (std::any_of(t->tile.data.begin(), t->tile.data.end(), [&](std::uint8_t b) { return b != expected; }))
                ADD_FAILURE() << "rank " << comms.rank() << ": tile at " << t->tile.x << "," << t->tile.y << " of view " << t->tile.view_id
                              << " carries another tile's pixels";
        }
        if (auto* k = std::get_if<cluster::FrameMark>(m)) {
            report.marks[k->frame] = k->tiles;
            if (k->frame == fails) {
                cluster::NodeStats stats;
                stats.rank = std::uint32_t(comms.rank());
                stats.frames_lost = 1;
                const auto bytes = cluster::encode(stats);
                MPI_Send(bytes.data(), int(bytes.size()), MPI_BYTE, mpi::gateway_rank, mpi::message_tag, comms.control());
            }
        }
        if (std::holds_alternative<cluster::PoseTick>(*m)) ++report.ticks;
    }
    const auto bytes = serialise(report);
    MPI_Send(bytes.data(), int(bytes.size()), MPI_UINT64_T, 0, report_tag, MPI_COMM_WORLD);
}

std::map<int, NodeReport> collect_reports() {
    std::map<int, NodeReport> reports;
    for (int rank = 1; rank < world_size; ++rank) {
        MPI_Status status;
        MPI_Probe(rank, report_tag, MPI_COMM_WORLD, &status);
        int count = 0;
        MPI_Get_count(&status, MPI_UINT64_T, &count);
        std::vector<std::uint64_t> bytes(static_cast<std::size_t>(count));
        MPI_Recv(bytes.data(), count, MPI_UINT64_T, rank, report_tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        reports[rank] = deserialise(bytes);
    }
    return reports;
}

Tile colour_tile(std::uint16_t view, int x, int y, int size) {
    Tile t;
    t.view_id = view;
    t.layer = Layer::color;
    t.codec = Codec::rgba8;
    t.x = std::uint16_t(x);
    t.y = std::uint16_t(y);
    t.w = t.h = std::uint16_t(size);
    t.raw_size = std::uint32_t(size * size * 4);
    t.data.assign(t.raw_size, std::uint8_t(view * 16 + x / size));
    return t;
}

struct Expected {
    std::map<int, std::set<std::uint64_t>> tiles;                       // rank → keys
    std::map<int, std::map<std::uint64_t, std::uint32_t>> tiles_per_frame;  // rank → frame → count
};

// How the fed frames change: as the remote would see a still scene from a head that walks about.
struct Scene {
    bool unchanged = false;  // after the first frame, every tile but those of one column is UNCHANGED
    bool walking = false;    // the head moves half a metre to and fro across the room, frame by frame
    std::function<void(int)> after_frame = nullptr;  // called with each frame's number once it is fed
    int changing_columns = 0;  // the column with content goes round the first this many (0: all of them)
};

// Feeds `frames` frames of a cube layout through the router to the fan-out; what each node must get.
Expected feed(MpiFanout& fanout, const config::ClusterConfig& c, int frames, int tile_size, std::chrono::milliseconds pace = 0ms,
              Scene scene = {}) {
    Expected expected;
    for (int f = 1; f <= frames; ++f) {
        HeadPose head = static_head(c.tracking);
        if (scene.walking) head.head_to_room = math::multiply(math::translation(0.5 * std::sin(f * 0.7), 0, 0.5 * std::cos(f * 0.5)), head.head_to_room);
        const auto plan = plan_views(c, head);
        const auto eyes = eyes_of(head, c.tracking.eye_offset_m, c.display.eye_separation_m);
        FrameBegin begin;
        begin.frame_id = std::uint64_t(f);
        begin.request_id = std::uint64_t(f);
        const int cells = c.views.face_size / tile_size;
        for (const PlannedView& v : plan.views) begin.views.push_back({v.spec, {0, 0, 0, 1}, std::uint16_t(cells), std::uint16_t(cells)});
        Router router(c, begin.views, eyes.middle);
        const std::uint64_t number = std::uint64_t(f);
        fanout.frame_begins(number, begin, true);
        fanout.pose_tick({std::uint64_t(f), 0, head.head_to_room, 0.065, cluster::tick_flag::link_up});
        for (const FrameView& v : begin.views)
            for (int y = 0; y < c.views.face_size; y += tile_size)
                for (int x = 0; x < c.views.face_size; x += tile_size) {
                    Tile t = colour_tile(v.spec.view_id, x, y, tile_size);
                    t.frame_id = begin.frame_id;
                    if (scene.unchanged && f > 1 && x != (f % (scene.changing_columns > 0 ? scene.changing_columns : cells)) * tile_size) {
                        t.tile_flags = tile_flag::unchanged;
                        t.data.clear();
                        t.raw_size = 0;
                    }
                    const auto& nodes = router.nodes_for(v.spec.view_id, x, y, tile_size, tile_size);
                    fanout.tile(number, std::make_shared<const Tile>(t), nodes);
                    for (int rank : nodes) {
                        expected.tiles[rank].insert(key(number, t));
                        ++expected.tiles_per_frame[rank][number];
                    }
                }
        fanout.frame_ends(number);
        if (scene.after_frame) scene.after_frame(f);
        std::this_thread::sleep_for(pace);  // the remote's frame rate
    }
    return expected;
}

config::ClusterConfig cube_cave(int face_size) {
    auto j = test::cave_json();
    j["views"] = {{"layout", "cubemap6"}, {"face_size", face_size}};
    return test::valid_config(j);
}

}  // namespace

TEST(MpiFanout, EveryTileReachesExactlyTheNodesThatNeedIt) {
    ASSERT_EQ(world_size, 5) << "run with mpirun -np 5";
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    if (comms.rank() != 0) return run_node(comms);
    const auto c = cube_cave(512);
    MpiFanout fanout(comms, 8);
    Expected expected;
    std::thread feeder([&] {
        expected = feed(fanout, c, 3, 128);
        fanout.stop();
    });
    fanout.run();
    feeder.join();
    const auto reports = collect_reports();
    std::size_t routed = 0;
    for (const auto& [rank, report] : reports) {
        EXPECT_EQ(report.tiles, expected.tiles[rank]) << "rank " << rank << " got other tiles than the router named";
        EXPECT_EQ(report.views, (std::map<std::uint64_t, std::uint64_t>{{1, 0}, {2, 1}, {3, 2}})) << "rank " << rank << ": views of every frame";
        for (std::uint64_t f = 1; f <= 3; ++f) EXPECT_EQ(report.marks.at(f), expected.tiles_per_frame[rank][f]) << "rank " << rank << " frame " << f;
        EXPECT_GE(report.ticks, 1u);
        routed += report.tiles.size();
    }
    EXPECT_LT(routed, 3u * 6 * 16 * 4) << "not a broadcast";
    EXPECT_GT(expected.tiles[1].size(), 0u);
    const std::uint64_t fed = 3u * 6 * 16;  // frames × faces × tiles a face
    for (const NodeCounters& n : fanout.counters()) {
        EXPECT_EQ(n.frames_dropped, 0u) << "rank " << n.rank;
        EXPECT_EQ(n.tiles_sent, expected.tiles[n.rank].size()) << "rank " << n.rank;
        EXPECT_EQ(n.tiles_sent + n.tiles_left_out, fed) << "rank " << n.rank << ": every tile either sent to it or counted as left out";
        EXPECT_EQ(n.frames_sent, 3u) << "rank " << n.rank;
    }
}

// A node that stalls holds every node's frames back: a frame one node lacks is one the nodes cannot agree
// on, so every node is sent the same frames, and where the stalled node's queue is full a new frame goes to
// none (counted as dropped for it alone).
TEST(MpiFanout, AStalledNodeGetsTheSameWholeFramesAsTheOthersAndOnlyItsQueueDrops) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    constexpr int stalled = 2, frames = 20;
    if (comms.rank() != 0) return run_node(comms, comms.rank() == stalled ? frames : 0);
    const auto c = cube_cave(512);
    MpiFanout fanout(comms, 6, 4);
    Expected expected;
    std::thread feeder([&] {
        // 64 KiB tiles, too big for MPI to buffer on the node's behalf, at about 16 frames/s; the stalled node
        // reads none of them until the last is fed.
        expected = feed(fanout, c, frames, 128, 60ms);
        fanout.stop();
    });
    fanout.run(10s);
    feeder.join();
    const auto reports = collect_reports();
    std::optional<std::set<std::uint64_t>> first;
    for (const auto& [rank, report] : reports) {
        // Whatever frame a node got a mark for, it got every tile of it: frames drop whole.
        std::set<std::uint64_t> marked;
        for (auto [frame, tiles] : report.marks) {
            const auto counted = std::count_if(report.tiles.begin(), report.tiles.end(),
                                               [&](std::uint64_t k) { return k / 10'000'000'000ull == frame; });
            EXPECT_EQ(std::uint32_t(counted), tiles) << "rank " << rank << " frame " << frame;
            EXPECT_EQ(tiles, expected.tiles_per_frame[rank][frame]) << "rank " << rank << " frame " << frame;
            marked.insert(frame);
        }
        // The stalled node can have at most its queue (6) and what was in flight (4 messages) when it woke.
        EXPECT_LE(marked.size(), 10u) << "rank " << rank;
        EXPECT_GE(marked.size(), 1u) << "rank " << rank;
        if (!first) first = marked;
        else EXPECT_EQ(marked, *first) << "rank " << rank << " got other frames than rank " << reports.begin()->first;
    }
    // What the gateway's requests are held by: the frames that went to no node, and none now that all is sent.
    const FrameSink::Intake intake = fanout.intake();
    EXPECT_TRUE(intake.can_take_frame);
    EXPECT_GE(intake.frames_refused, 8u);
    for (const NodeCounters& n : fanout.counters()) {
        // Every frame either sent to a node, or dropped (its own queue full) or withheld (another's) for it.
        EXPECT_EQ(n.frames_sent + n.frames_dropped + n.frames_withheld, std::uint64_t(frames)) << "rank " << n.rank;
        EXPECT_EQ(n.frames_dropped + n.frames_withheld, intake.frames_refused) << "rank " << n.rank << ": a frame refused goes to no node";
        if (n.rank == stalled) {
            EXPECT_GE(n.frames_dropped, 10u);
        } else {
            // A node that reads may be descheduled long enough on a machine this busy to fill its queue once or twice.
            EXPECT_LE(n.frames_dropped, std::uint64_t(frames) * 2 / 10) << "rank " << n.rank;
            EXPECT_GE(n.frames_withheld, 8u) << "rank " << n.rank << ": the stalled node's frames were not held back";
        }
    }
}

// A still scene whose tiles the remote marks UNCHANGED, a head that walks about (cube faces' tiles come
// into a node's screens and leave them) and a node that stalls (its queue drops frames): every frame a
// node gets a mark for can be decoded there. Each UNCHANGED tile it gets came to it in the frame before,
// which it has whole; the others came as their last content.
TEST(MpiFanout, EveryFrameANodeGetsCanBeDecodedThereThoughTilesAreUnchanged) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    constexpr int stalled = 3, frames = 24, tile_size = 128, changing_columns = 2;
    if (comms.rank() != 0) return run_node(comms, comms.rank() == stalled ? frames / 2 : 0);
    const auto c = cube_cave(512);
    MpiFanout fanout(comms, 3, 4);
    Expected expected;
    std::thread feeder([&] {
        // Two columns change, the others stay: the frame after those that went to no node still keeps some.
        expected = feed(fanout, c, frames, tile_size, 40ms, Scene{true, true, nullptr, changing_columns});
        fanout.stop();
    });
    fanout.run(10s);
    feeder.join();
    constexpr std::uint64_t frame_key = 10'000'000'000ull;
    const auto reports = collect_reports();
    std::uint64_t kept_across_a_gap = 0;  // UNCHANGED flags of frames that keep an older frame than the one before
    for (const auto& [rank, report] : reports) {
        for (auto [frame, tiles] : report.marks) EXPECT_EQ(tiles, expected.tiles_per_frame[rank][frame]) << "rank " << rank << " frame " << frame;
        for (std::uint64_t k : report.unchanged) {
            const std::uint64_t frame = k / frame_key;
            if (!report.marks.contains(frame)) continue;  // a frame the node never completes needs nothing
            const std::uint64_t keeps = report.views.at(frame);
            kept_across_a_gap += keeps + 1 < frame;
            // No frame between changed it (the column with content goes round the first changing_columns).
            const std::uint64_t x = k % 10'000;
            for (std::uint64_t between = keeps + 1; between < frame; ++between)
                EXPECT_NE(x, between % changing_columns * tile_size) << "rank " << rank << ": frame " << frame << " keeps tile " << k % frame_key << " of frame " << keeps
                                                << ", which frame " << between << " changed";
            EXPECT_TRUE(report.marks.contains(keeps)) << "rank " << rank << ": frame " << frame << " keeps tiles of frame " << keeps
                                                      << ", which it does not have";
            EXPECT_TRUE(report.tiles.contains(k - (frame - keeps) * frame_key))
                << "rank " << rank << ": frame " << frame << " keeps tile " << k % frame_key << " of frame " << keeps << ", which did not bring it";
        }
        if (!expected.tiles[rank].empty()) {
            EXPECT_GT(report.unchanged.size(), 0u) << "rank " << rank << ": held tiles still go as flags";
        }
        const auto after_stall = std::count_if(report.marks.begin(), report.marks.end(), [](auto m) { return m.first > frames / 2; });
        EXPECT_GE(after_stall, 1) << "rank " << rank << " shows frames again";
    }
    std::uint64_t resent_to_readers = 0;
    for (const NodeCounters& n : fanout.counters()) {
        if (n.rank == stalled) {
            EXPECT_GE(n.frames_dropped, 1u);
            EXPECT_GT(n.tiles_resent, 0u) << "what the frames it lost changed came as content";
        } else {
            resent_to_readers += n.tiles_resent;
        }
    }
    EXPECT_GT(resent_to_readers, 0u) << "the walking head brought tiles into some node's screens";
    EXPECT_GT(kept_across_a_gap, 0u) << "after frames that went to no node, what they did not change still went as flags";
}

// A node that could not complete a frame (a tile that did not decode there) says so in its stats; the
// frame after that goes to it whole, and to the others with its UNCHANGED tiles as flags.
TEST(MpiFanout, ANodeThatCouldNotCompleteAFrameGetsTheNextOneWhole) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    constexpr int failing = 1;
    if (comms.rank() != 0) return run_node(comms, 0, comms.rank() == failing ? 1 : 0);
    const auto c = cube_cave(512);
    MpiFanout fanout(comms, 8);
    Expected expected;
    bool heard = false;
    const auto wait_for_the_failure = [&](int frame) {
        if (frame != 1) return;
        for (const auto give_up = std::chrono::steady_clock::now() + 10s; !heard && std::chrono::steady_clock::now() < give_up;) {
            for (const NodeCounters& n : fanout.counters()) heard = heard || (n.rank == failing && n.reported && n.reported->frames_lost == 1);
            std::this_thread::sleep_for(5ms);
        }
    };
    std::thread feeder([&] {
        expected = feed(fanout, c, 2, 128, 0ms, Scene{true, false, wait_for_the_failure});
        fanout.stop();
    });
    fanout.run();
    feeder.join();
    ASSERT_TRUE(heard) << "the node's stats never came";
    const auto reports = collect_reports();
    for (const auto& [rank, report] : reports) {
        EXPECT_EQ(report.marks.size(), 2u) << "rank " << rank;
        const auto flags_of_frame_2 = std::count_if(report.unchanged.begin(), report.unchanged.end(),
                                                    [](std::uint64_t k) { return k / 10'000'000'000ull == 2; });
        if (rank == failing) {
            EXPECT_EQ(flags_of_frame_2, 0) << "frame 2 came whole to the node without frame 1";
        } else if (!expected.tiles[rank].empty()) {
            EXPECT_GT(flags_of_frame_2, 0) << "rank " << rank;
        }
    }
}

// The gateway's last frame and then Stop, both already at the node when it next reads: the frame first,
// although control is probed first (a Stop let through before it lost the last frame's mark, now and then).
TEST(MpiFanout, FramesSentBeforeStopAreReceivedBeforeIt) {
    mpi::ClusterComms comms(MPI_COMM_WORLD);
    if (comms.rank() == 0) {
        const auto mark = cluster::encode(cluster::FrameMark{7, 0});
        const auto stop = cluster::encode(cluster::Stop{});
        for (int rank = 1; rank < comms.size(); ++rank) {
            MPI_Send(mark.data(), int(mark.size()), MPI_BYTE, rank, mpi::message_tag, comms.frames());
            MPI_Send(stop.data(), int(stop.size()), MPI_BYTE, rank, mpi::message_tag, comms.control());
        }
        MPI_Barrier(MPI_COMM_WORLD);
        return;
    }
    MPI_Barrier(MPI_COMM_WORLD);  // both were sent before the node reads (small: MPI sent them at once)
    displaynode::Receiver receiver(comms);
    std::vector<std::string> order;
    for (int i = 0; i < 2; ++i) {
        auto got = receiver.receive(2s);
        const auto* m = std::get_if<cluster::ClusterMessage>(&got);
        order.push_back(!m ? "nothing" : std::holds_alternative<cluster::FrameMark>(*m) ? "mark" : std::holds_alternative<cluster::Stop>(*m) ? "stop" : "other");
    }
    EXPECT_EQ(order, (std::vector<std::string>{"mark", "stop"})) << "rank " << comms.rank();
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    mpi::MpiRuntime runtime(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &world_size);
    if (world_rank != 0) ::testing::GTEST_FLAG(print_time) = false;
    const int result = RUN_ALL_TESTS();
    int worst = 0;
    MPI_Allreduce(&result, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return worst;
}
