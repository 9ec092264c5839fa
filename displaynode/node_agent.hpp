#pragma once
// One display node's loop (DESIGN.md: the agent), on one thread (in the job:
// the node's MPI thread). Frames from the gateway go into the FrameStore as they come, and are
// decoded on the DecodeThread, which the loop never waits for; each
// pose tick from the gateway drives one local frame: every screen of this node
// is drawn from the current remote frame, the node waits at the swap barrier
// (which also agrees on the frame complete on every node), presents, logs the
// swap, and about once a second reports its figures to the gateway (every
// other second with its screens' images). Stop from the gateway ends it: the
// images on their way are let through, and run() returns. The link, the
// barrier, the presenter, the reprojection and the clock are injected: the
// job passes MPI's and the steady clock, tests their own.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/time/clock.hpp"
#include "common/config/cluster_config.hpp"
#include "displaynode/store/decode_thread.hpp"
#include "displaynode/reproject/eye_reprojection.hpp"
#include "displaynode/store/frame_store.hpp"
#include "displaynode/menu/menu_texture.hpp"
#include "displaynode/reproject/local_layer.hpp"
#include "displaynode/present/presenter.hpp"
#include "displaynode/receive/node_link.hpp"
#include "displaynode/reproject/reprojection.hpp"
#include "displaynode/store/swap_barrier.hpp"
#include "displaynode/present/swap_log.hpp"

namespace hrr::displaynode {

struct AgentFigures {
    std::uint64_t ticks = 0, swaps = 0, late_swaps = 0, errors = 0;
    std::uint64_t presented_frame = 0;  // the gateway's number; 0 before the first
    std::int32_t presented_timestep = -1;
    double local_fps = 0;
    double draw_ms = 0;  // the last drawing of every screen
    std::uint64_t redraws_skipped = 0;  // ticks whose pose, frame and mark were those of the images already drawn
    std::uint64_t image_rounds = 0;     // rounds of screen images offered to the status page (only when they changed)
    double hole_fraction = 0;  // of the screens on the last tick before a report (reprojecting modes)
};

class NodeAgent {
public:
    // `reprojection` draws the remote's views into each eye: the CPU's (CpuEyeReprojection) or the GPU's.
    // `rank`: this node's world rank (its screens are those whose `node` it is).
    NodeAgent(const config::ClusterConfig& config, int rank, NodeLink& link, SwapBarrier& barrier, Presenter& presenter, ThreadPool& pool,
              EyeReprojection& reprojection, NowFunction now = steady_now());
    // Until Stop comes from the gateway, or `give_up` passes without any message (the gateway is gone),
    // or 5 s after `signalled` turns true (a signal to this node itself).
    void run(std::chrono::seconds give_up = std::chrono::seconds(30), const std::atomic<bool>* signalled = nullptr);

    // One turn of run(): what the decoder finished joins the store, and the next message (waiting at most
    // `wait`) is handled; a pose tick draws, agrees and swaps.
    enum class Step { nothing, message, error, stop };
    Step step(std::chrono::milliseconds wait);
    // Until every frame handed to the decoder has decoded (tests: so that the next tick counts it).
    void wait_until_decoded() { decoder_.wait_until_idle(); }

    const AgentFigures& figures() const { return figures_; }
    std::uint64_t current_frame() const { return current_ ? current_->number : 0; }  // the frame drawn from the next tick

private:
    struct Screen {
        std::string name;
        std::array<int, 2> size;
        std::vector<std::uint16_t> view_ids;  // `screens` numbering, in eye order: one, or left and right
        Image<Rgba8> image;
        Image<float> depth;                   // reprojection's buffers, at the views' resolution, one eye at a time
        Image<Rgba8> reprojected;             // views.scale below 1 only: then scaled to the screen
    };
    void on_tick(const protocol::cluster::PoseTick& tick);
    // The tick's wand while it is tracked and display.wand_ray draws it.
    std::optional<math::Mat4> wand_of(const protocol::cluster::PoseTick& tick) const;
    void draw(const protocol::cluster::PoseTick& tick, bool link_down_long, bool measure_holes);
    // The frame a round agreed on becomes the one drawn, where the round was not late.
    void take_agreed(const SwapRound& round);
    // One eye of a screen, reprojected for the tick's head from every view of the frame that can add to it.
    void reproject_eye(Screen& screen, const protocol::ViewSpec& eye_view, const protocol::cluster::PoseTick& tick, ImageView<Rgba8> out);
    void report(std::chrono::steady_clock::time_point now);
    void absorb_decoded();  // what the DecodeThread finished joins the store

    const config::ClusterConfig& config_;
    const int rank_;
    NowFunction now_;
    config::ClusterConfig screens_config_;  // the same with the `screens` layout: each screen's own projections
    EyeReprojection& reprojection_;
    std::vector<const DecodedView*> eye_views_;  // the views of the current frame that add to the eye being drawn
    std::vector<const DecodedView*> older_views_;  // the same of the previous frame: where the current leave holes (hole_fill.hpp)
    ThreadPool& pool_;
    MenuTexture menu_texture_;
    LocalLayer local_;  // local_content and the menu, composited by depth after the remote's reprojection
    NodeLink& link_;
    SwapBarrier& barrier_;
    Presenter& presenter_;
    FrameStore store_;
    DecodeThread decoder_;
    std::optional<SwapLog> swap_log_;
    std::vector<Screen> screens_;
    Rgba8 background_;
    std::shared_ptr<const DecodedFrame> current_;
    std::shared_ptr<const DecodedFrame> previous_;  // the frame agreed on before current_: the same on every node
    struct DrawnFor {  // what the screens' images show
        math::Mat4 head;
        std::uint64_t frame;  // the gateway's number; 0: none
        bool link_down_mark;
        double eye_separation_m;
        math::Mat4 model;  // the tick's N · scene.to_room
        std::array<double, 4> clip_plane;
        std::optional<math::Mat4> wand;  // with display.wand_ray: its ray moves with it
        std::optional<protocol::cluster::MenuShown> menu;
        bool operator==(const DrawnFor&) const = default;
    };
    std::optional<DrawnFor> drawn_for_;
    std::optional<DrawnFor> offered_for_;  // what the images last offered to the status page showed
    bool holes_measured_ = false;  // in the images drawn last
    std::optional<std::chrono::steady_clock::time_point> link_down_since_;
    std::chrono::steady_clock::time_point last_report_;
    std::uint64_t swaps_at_report_ = 0;
    std::uint64_t lost_reported_ = 0;  // frames_lost as the gateway last heard it
    std::uint64_t last_tick_ = 0;  // the gateway's; ticks count the barrier's rounds
    AgentFigures figures_;
};

}  // namespace hrr::displaynode
