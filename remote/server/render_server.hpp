#pragma once
// The server half of HRR/1 as a library any renderer can use (remote/server/renderer.hpp):
// it admits the display system, answers BOUNDS, ANIMATION and VARIANT, keeps
// CODEC_SETTINGS and LIGHTS, spoils requests it has not started, and runs the
// frame path as a two-stage pipeline: a render thread renders the newest
// request while an encode thread encodes and sends the previous frame
// (FRAME_BEGIN, tiles, FRAME_END with its stage times).
//
// Admission: any number of connections may arrive; each must say a valid
// HELLO within the handshake timeout, and only then may it take the one
// client slot. Connections still waiting for their HELLO are capped; a second
// valid client is told ERROR 11 and closed. Idle connections therefore never
// keep the display system out.
//
// Budgets: a request over max_request_pixels is refused (ERROR 6); tiles are
// made small enough for the client's max_payload; the send queue is watched
// (SendPacing) so a slow link drops whole frames instead of dying.
//
// Threads: the session handlers run on the I/O thread(s); every Renderer
// call runs on the render thread (the constructor's scene_info() aside), so a
// Renderer needs no locking of its own. What the handlers need of the scene
// they read from a snapshot the render thread refreshes.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "common/concurrency/bounded_queue.hpp"
#include "common/concurrency/callback_guard.hpp"
#include "common/concurrency/thread_pool.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "protocol/session.hpp"
#include "remote/server/renderer.hpp"
#include "remote/server/request_queue.hpp"
#include "remote/server/send_pacing.hpp"

namespace hrr::remote {

struct ServerOptions {
    std::string software = "hrr-render-server/0.1";
    unsigned threads = 0;  // for encoding (the renderer has its own); 0: all cores
    protocol::codec::EntropyLevel entropy_level;
    std::array<float, 4> background{0.1f, 0.1f, 0.15f, 1.0f};
    std::chrono::milliseconds handshake_timeout{10000};  // TLS handshake and HELLO, from accept
    std::chrono::milliseconds idle_timeout{30000};
    std::chrono::milliseconds ping_interval{2000};
    std::chrono::milliseconds write_timeout{20000};
    std::size_t max_pending_connections = 16;            // waiting for their HELLO
    std::uint64_t max_request_pixels = 64ull << 20;      // all views of one request together
    std::size_t send_floor_bytes = std::size_t{1} << 20; // SendPacing's smallest "frame"
};

struct ServerCounters {
    std::uint64_t frames_sent = 0;
    std::uint64_t frames_dropped = 0;         // rendered, then dropped whole: the link had no room
    std::uint64_t frames_with_smaller_tiles = 0;  // tile size cut to fit the client's max_payload
    std::uint64_t requests_spoiled = 0;
    std::uint64_t requests_over_budget = 0;
    std::uint64_t clients_served = 0;
    std::uint64_t connections_refused = 0;    // over the pending cap, or a second client
    std::size_t pending_connections = 0;      // now, waiting for their HELLO
    bool has_client = false;                  // now, a display system holds the slot
    std::size_t peak_queued_bytes = 0;        // high-water mark of the send queue plus the frame just handed to it
    double last_render_ms = 0;
    double last_encode_ms = 0;
};

class RenderServer {
public:
    RenderServer(Renderer& renderer, ServerOptions options);
    ~RenderServer();
    RenderServer(const RenderServer&) = delete;
    RenderServer& operator=(const RenderServer&) = delete;

    // Serves a connected socket (either side may have opened it).
    void serve(boost::asio::ip::tcp::socket socket, bool accepted, std::shared_ptr<boost::asio::ssl::context> tls);
    // Called on an I/O thread whenever a connection ends, admitted or not
    // (a server that dials out dials again).
    void on_connection_closed(std::function<void(const protocol::CloseReason&)> callback);
    // Called once, on an I/O thread (or at once), when stop() has closed every connection.
    void on_stopped(std::function<void()> callback);
    ServerCounters counters() const;
    // BYE to the client, ERROR 11 to connections still waiting; no new ones.
    void stop();

private:
    struct RenderedFrame {
        std::uint64_t generation = 0;
        RenderJob job;
        std::uint32_t modification_count = 0;
        std::vector<Image<Rgba8>> colors;
        std::vector<Image<float>> depths;
        double render_ms = 0;
        double composite_ms = 0;
    };

    void handle(protocol::Session& session, protocol::Message&& message);
    void admit(protocol::Session& session);
    void handle_request(protocol::Session& session, protocol::ViewRequest&& request);
    void connection_closed(protocol::Session& session, const protocol::CloseReason& why);
    void link_drained();
    std::shared_ptr<protocol::Session> client_of(std::uint64_t generation) const;
    bool is_client(const protocol::Session& session) const;
    SceneInfo scene_snapshot() const;
    void stopped_if_idle(std::unique_lock<std::mutex>& lock);

    void render_loop();
    void wait_for_room();
    std::optional<RenderedFrame> render(RenderJob&& job);
    void encode_loop();
    void send_frame(protocol::Session& session, protocol::codec::FrameEncoder& encoder, std::uint64_t frame_id,
                    RenderedFrame& frame);

    Renderer& renderer_;
    ServerOptions options_;
    ThreadPool encode_pool_;  // the renderer brings its own pool for rendering

    mutable std::mutex mutex_;  // guards everything down to room_
    std::shared_ptr<protocol::Session> client_;
    std::vector<std::shared_ptr<protocol::Session>> pending_;
    std::uint64_t generation_ = 0;  // the admitted client's; 0: none
    ServerCounters counters_;
    SceneInfo scene_;  // what the handlers tell clients; the render thread refreshes it
    SendPacing pacing_;
    bool stopping_ = false;
    std::function<void(const protocol::CloseReason&)> on_connection_closed_;
    std::function<void()> on_stopped_;
    std::condition_variable room_;  // the client's send queue drained, or the client changed

    RequestQueue requests_;
    BoundedQueue<RenderedFrame> rendered_{1};
    CallbackGuard guard_;  // the sessions' handlers reach this object only through it
    std::thread render_thread_;
    std::thread encode_thread_;
};

}  // namespace hrr::remote
