#pragma once
// The server half of HRR/1 as a library any renderer can use (remote/server/renderer.hpp):
// it owns the client connection (protocol::Session), answers BOUNDS,
// ANIMATION and VARIANT, keeps CODEC_SETTINGS and LIGHTS, spoils requests it
// has not started, and runs the frame path as a two-stage pipeline: a render
// thread renders the newest request while an encode thread encodes and sends
// the previous frame (FRAME_BEGIN, tiles, FRAME_END with its stage times).
// One display system is served at a time; a second client is told so and closed.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <memory>
#include <mutex>
#include <thread>

#include "common/concurrency/bounded_queue.hpp"
#include "common/concurrency/thread_pool.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "protocol/session.hpp"
#include "remote/server/renderer.hpp"
#include "remote/server/request_queue.hpp"

namespace hrr::remote {

struct ServerOptions {
    std::string software = "hrr-render-server/0.1";
    unsigned threads = 0;  // for encoding (the renderer has its own); 0: all cores
    protocol::codec::EntropyLevel entropy_level;
    std::array<float, 4> background{0.1f, 0.1f, 0.15f, 1.0f};
    std::chrono::milliseconds handshake_timeout{10000};
    std::chrono::milliseconds idle_timeout{30000};
    std::chrono::milliseconds ping_interval{2000};
};

struct ServerCounters {
    std::uint64_t frames_sent = 0;
    std::uint64_t requests_spoiled = 0;
    std::uint64_t clients_served = 0;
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
    // Called on the I/O thread when a client's connection has ended.
    void on_client_gone(std::function<void(const protocol::CloseReason&)> callback) { on_client_gone_ = std::move(callback); }
    ServerCounters counters() const;
    void stop();

private:
    struct RenderedFrame {
        std::uint64_t generation = 0;
        RenderJob job;
        std::vector<Image<Rgba8>> colors;
        std::vector<Image<float>> depths;
        double render_ms = 0;
        double composite_ms = 0;
    };

    void handle(protocol::Session& session, protocol::Message&& message);
    void render_loop();
    void encode_loop();

    Renderer& renderer_;
    ServerOptions options_;
    ThreadPool encode_pool_;  // the renderer brings its own pool for rendering

    mutable std::mutex mutex_;  // guards the session pointer, its generation and the counters
    std::shared_ptr<protocol::Session> session_;
    std::uint64_t generation_ = 0;
    ServerCounters counters_;

    RequestQueue requests_;
    BoundedQueue<RenderedFrame> rendered_{1};
    std::function<void(const protocol::CloseReason&)> on_client_gone_;
    std::thread render_thread_;
    std::thread encode_thread_;
};

}  // namespace hrr::remote
