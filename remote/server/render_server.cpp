#include "remote/server/render_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "protocol/codec/frame_decoder.hpp"
#include "protocol/codec/tile_budget.hpp"

namespace hrr::remote {

using namespace protocol;
namespace asio = boost::asio;

namespace {
double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}
std::uint64_t pixels_of(const ViewRequest& request) {
    std::uint64_t pixels = 0;
    for (const ViewSpec& v : request.views) pixels += std::uint64_t{v.width} * v.height;
    return pixels;
}
}  // namespace

RenderServer::RenderServer(Renderer& renderer, ServerOptions options)
    : renderer_(renderer),
      options_(std::move(options)),
      encode_pool_(options_.threads),
      scene_(renderer_.scene_info()),
      pacing_(options_.send_floor_bytes) {
    // The threads start last: they read the members above.
    render_thread_ = std::thread([this] { render_loop(); });
    encode_thread_ = std::thread([this] { encode_loop(); });
}

RenderServer::~RenderServer() {
    stop();
    guard_.revoke();  // from here on no session handler reaches this object
    if (render_thread_.joinable()) render_thread_.join();
    if (encode_thread_.joinable()) encode_thread_.join();
}

void RenderServer::on_connection_closed(std::function<void(const CloseReason&)> callback) {
    std::lock_guard lock(mutex_);
    on_connection_closed_ = std::move(callback);
}

void RenderServer::on_stopped(std::function<void()> callback) {
    std::unique_lock lock(mutex_);
    on_stopped_ = std::move(callback);
    if (stopping_) stopped_if_idle(lock);
}

void RenderServer::stop() {
    requests_.close();
    rendered_.close();
    std::shared_ptr<Session> client;
    std::vector<std::shared_ptr<Session>> pending;
    {
        std::unique_lock lock(mutex_);
        stopping_ = true;
        client = client_;
        pending = pending_;
        room_.notify_all();
        stopped_if_idle(lock);
    }
    if (client) client->close(0);
    for (const auto& s : pending) s->fail({ErrorCode::shutting_down, "the server is stopping"});
}

void RenderServer::stopped_if_idle(std::unique_lock<std::mutex>& lock) {
    if (!stopping_ || client_ || !pending_.empty() || !on_stopped_) return;
    auto callback = std::move(on_stopped_);
    on_stopped_ = nullptr;
    lock.unlock();
    callback();
    lock.lock();
}

ServerCounters RenderServer::counters() const {
    std::lock_guard lock(mutex_);
    ServerCounters c = counters_;
    c.requests_spoiled = requests_.spoiled();
    c.pending_connections = pending_.size();
    c.has_client = client_ != nullptr;
    return c;
}

void RenderServer::serve(asio::ip::tcp::socket socket, bool accepted, std::shared_ptr<asio::ssl::context> tls) {
    SessionOptions o;
    o.hello = Hello{Role::server, 1, 1, all_codecs_mask, default_max_payload, options_.software};
    o.handshake_timeout = options_.handshake_timeout;
    o.idle_timeout = options_.idle_timeout;
    o.ping_interval = options_.ping_interval;
    o.write_timeout = options_.write_timeout;
    auto session = Session::create(std::move(socket), std::move(tls), accepted, o);
    session->on_closed(guard_.wrap([this](Session& s, const CloseReason& why) { connection_closed(s, why); }));
    std::optional<ProtocolError> refusal;
    {
        std::lock_guard lock(mutex_);
        if (stopping_) {
            refusal = ProtocolError{ErrorCode::shutting_down, "the server is stopping"};
        } else if (pending_.size() >= options_.max_pending_connections) {
            refusal = ProtocolError{ErrorCode::shutting_down, std::to_string(pending_.size()) +
                                                                  " connections are already waiting for their HELLO; try again later"};
        }
        if (refusal) ++counters_.connections_refused;
        else pending_.push_back(session);
    }
    if (refusal) {
        spdlog::warn("{}: refused: {}", session->peer_address(), refusal->text);
        session->refuse(*refusal);
        return;
    }
    session->on_message(guard_.wrap([this](Session& s, Message&& m) { handle(s, std::move(m)); }));
    session->on_drained(guard_.wrap([this](std::size_t) { link_drained(); }));
    session->start();
}

void RenderServer::admit(Session& s) {
    std::shared_ptr<Session> refused_because;
    SceneInfo scene;
    {
        std::lock_guard lock(mutex_);
        const auto it = std::find_if(pending_.begin(), pending_.end(), [&](const auto& p) { return p.get() == &s; });
        if (it == pending_.end()) return;  // closed meanwhile
        std::shared_ptr<Session> session = *it;
        pending_.erase(it);
        if (client_) {
            refused_because = client_;
            ++counters_.connections_refused;
            pending_.push_back(session);  // still ours until its close handler runs
        } else {
            client_ = session;
            ++generation_;
            ++counters_.clients_served;
            pacing_ = SendPacing(options_.send_floor_bytes);
            requests_.reset();  // under the lock: no other client's close can interleave
            scene = scene_;
        }
    }
    if (refused_because) {
        spdlog::warn("{}: refused: already serving {}", s.peer_address(), refused_because->peer_address());
        s.fail({ErrorCode::shutting_down, "this server is serving another display system"});
        return;
    }
    spdlog::info("serving {} ({})", s.peer_address(), s.peer_hello() ? s.peer_hello()->software : "");
    // PROTOCOL.md: the parameters right after HELLO, before any frame; a count 0 says "none".
    if (scene.parameters.empty()) s.send(ParameterInfo{});
    for (const ParameterInfo& info : scene.parameters) s.send(info);
    s.send(AnimationInfo{scene.timestep_count, requests_.timestep()});
    for (const auto& [name, visible] : scene.variants) s.send(VariantInfo{name, visible});
}

bool RenderServer::is_client(const Session& s) const {
    std::lock_guard lock(mutex_);
    return client_.get() == &s;
}

std::shared_ptr<Session> RenderServer::client_of(std::uint64_t generation) const {
    std::lock_guard lock(mutex_);
    return generation_ == generation ? client_ : nullptr;
}

void RenderServer::connection_closed(Session& s, const CloseReason& why) {
    std::function<void(const CloseReason&)> callback;
    bool was_client = false;
    {
        std::unique_lock lock(mutex_);
        std::erase_if(pending_, [&](const auto& p) { return p.get() == &s; });
        if (client_.get() == &s) {
            client_.reset();
            requests_.reset();
            was_client = true;
        }
        callback = on_connection_closed_;
        room_.notify_all();
        stopped_if_idle(lock);
    }
    if (was_client) {
        spdlog::info("client {} gone{}{}", s.peer_address(), why.error ? ": " : "", why.error ? why.error->text : "");
    }
    if (callback) callback(why);
}

void RenderServer::link_drained() {
    // Taking the lock orders this wake-up after the render thread's check of the queue.
    { std::lock_guard lock(mutex_); }
    room_.notify_all();
}

SceneInfo RenderServer::scene_snapshot() const {
    std::lock_guard lock(mutex_);
    return scene_;
}

void RenderServer::handle(Session& s, Message&& message) {
    if (std::holds_alternative<Hello>(message)) return admit(s);
    // A connection refused after its HELLO may still have had messages in flight.
    if (!is_client(s)) return;
    if (auto* request = std::get_if<ViewRequest>(&message)) {
        handle_request(s, std::move(*request));
    } else if (auto* settings = std::get_if<CodecSettings>(&message)) {
        requests_.set_settings(*settings);
    } else if (auto* lights = std::get_if<Lights>(&message)) {
        requests_.set_lights(lights->lights);
    } else if (auto* animation = std::get_if<Animation>(&message)) {
        const std::uint32_t count = std::max<std::uint32_t>(1, scene_snapshot().timestep_count);
        const std::int32_t wanted =
            animation->timestep < 0 ? requests_.timestep() : std::int32_t(std::min<std::uint32_t>(std::uint32_t(animation->timestep), count - 1));
        requests_.set_timestep(wanted);
        s.send(AnimationInfo{count, wanted});
    } else if (auto* variant = std::get_if<Variant>(&message)) {
        const auto variants = scene_snapshot().variants;
        if (std::none_of(variants.begin(), variants.end(), [&](const auto& v) { return v.first == variant->name; })) {
            // Not fatal to the link: the client learns the real names from VARIANT_INFO.
            spdlog::warn("{}: VARIANT '{}' does not exist; ignored", s.peer_address(), variant->name);
            return;
        }
        requests_.set_variant(variant->name, variant->visible);
        s.send(VariantInfo{variant->name, variant->visible});
    } else if (auto* parameter = std::get_if<Parameter>(&message)) {
        // The session has already held it against what admit() announced (ERROR 6 otherwise).
        requests_.set_parameter(*parameter);
    } else if (std::holds_alternative<BoundsRequest>(message)) {
        const SceneInfo scene = scene_snapshot();
        s.send(Bounds{scene.center, scene.radius, scene.modification_count});
    }
}

void RenderServer::handle_request(Session& s, ViewRequest&& request) {
    const std::uint64_t pixels = pixels_of(request);
    std::uint64_t generation = 0;
    {
        std::lock_guard lock(mutex_);
        if (pixels > options_.max_request_pixels) ++counters_.requests_over_budget;
        generation = generation_;
    }
    if (pixels > options_.max_request_pixels) {
        s.fail({ErrorCode::value_out_of_range, "VIEW_REQUEST " + std::to_string(request.request_id) + " asks for " +
                                                   std::to_string(pixels) + " pixels, over this server's budget of " +
                                                   std::to_string(options_.max_request_pixels) + " (--max-request-pixels)"});
        return;
    }
    requests_.push(std::move(request), generation);
}

void RenderServer::wait_for_room() {
    std::unique_lock lock(mutex_);
    room_.wait(lock, [&] { return stopping_ || !client_ || pacing_.room_to_render(client_->queued_bytes()); });
}

void RenderServer::render_loop() {
    while (true) {
        wait_for_room();
        auto job = requests_.next();
        if (!job) return;
        if (!client_of(job->generation)) continue;  // its client is gone
        auto frame = render(std::move(*job));
        if (frame && !rendered_.push(std::move(*frame))) return;
    }
}

std::optional<RenderServer::RenderedFrame> RenderServer::render(RenderJob&& job) {
    const auto start = std::chrono::steady_clock::now();
    RenderedFrame frame;
    frame.generation = job.generation;
    try {
        if (!job.variant_changes.empty() || !job.parameter_changes.empty()) {
            for (const auto& [name, visible] : job.variant_changes) renderer_.set_variant_visible(name, visible);
            for (const Parameter& p : job.parameter_changes) renderer_.set_parameter(p.parameter_id, p.value);
            SceneInfo refreshed = renderer_.scene_info();
            {
                std::lock_guard lock(mutex_);
                scene_ = refreshed;
            }
            // The confirmation goes out before this frame's FRAME_BEGIN, which the encode thread sends later.
            if (auto client = client_of(job.generation))
                for (const Parameter& p : job.parameter_changes)
                    if (p.parameter_id < refreshed.parameters.size()) client->send(refreshed.parameters[p.parameter_id]);
        }
        std::uint32_t timestep_count = 1;
        {
            std::lock_guard lock(mutex_);
            timestep_count = std::max<std::uint32_t>(1, scene_.timestep_count);
            frame.modification_count = scene_.modification_count;
        }
        // FRAME_BEGIN says the timestep actually rendered.
        job.timestep = std::clamp<std::int32_t>(job.timestep, 0, std::int32_t(timestep_count) - 1);
        for (const ViewSpec& view : job.request.views) {
            frame.colors.emplace_back(view.width, view.height);
            frame.depths.emplace_back(view.width, view.height);
            renderer_.render(view, job.timestep, job.lights, options_.background, frame.colors.back().view(), frame.depths.back().view());
            frame.composite_ms += renderer_.last_composite_ms();
        }
    } catch (const std::exception& e) {
        // A request the renderer cannot honour (or memory it cannot have) must not kill the server: the client is told.
        spdlog::error("request {} cannot be rendered: {}", job.request.request_id, e.what());
        if (auto client = client_of(job.generation))
            client->fail({ErrorCode::value_out_of_range, std::string("the renderer refused this request: ") + e.what()});
        return std::nullopt;
    }
    frame.render_ms = ms_since(start);
    frame.job = std::move(job);
    return frame;
}

void RenderServer::encode_loop() {
    std::uint64_t encoder_generation = 0;
    std::uint64_t frame_id = 0;
    std::unique_ptr<codec::FrameEncoder> encoder;
    while (auto frame = rendered_.pop()) {
        const auto session = client_of(frame->generation);
        if (!session || !session->is_open()) continue;  // its client is gone: nobody to send it to
        if (!encoder || encoder_generation != frame->generation) {
            // A new client starts with no "previous frame": nothing can be UNCHANGED for it.
            encoder = std::make_unique<codec::FrameEncoder>(encode_pool_);
            encoder_generation = frame->generation;
            frame_id = 0;
        }
        bool drop = false;
        {
            std::lock_guard lock(mutex_);
            drop = pacing_.must_drop(session->queued_bytes());
            if (drop) ++counters_.frames_dropped;
        }
        if (drop) {
            // Dropped whole, before its FRAME_BEGIN; its request is owed a frame unless a newer one is pending.
            spdlog::debug("{}: frame for request {} dropped: {} bytes wait to be sent", session->peer_address(),
                          frame->job.request.request_id, session->queued_bytes());
            requests_.requeue(std::move(frame->job.request), frame->generation);
            continue;
        }
        send_frame(*session, *encoder, ++frame_id, *frame);
    }
}

void RenderServer::send_frame(Session& session, codec::FrameEncoder& encoder, std::uint64_t frame_id, RenderedFrame& frame) {
    const auto start = std::chrono::steady_clock::now();
    CodecSettings settings = frame.job.settings;
    const auto peer = session.peer_hello();
    const std::uint32_t max_payload = peer ? peer->max_payload : default_max_payload;
    const auto fitting = codec::tile_size_within(settings, max_payload);
    if (!fitting) {
        session.fail({ErrorCode::value_out_of_range, "no tile size fits max_payload " + std::to_string(max_payload)});
        return;
    }
    const bool smaller = *fitting != settings.tile_size;
    settings.tile_size = *fitting;
    encoder.set_settings(settings, options_.entropy_level);
    encoder.retain_only(frame.job.request.views);

    FrameBegin begin;
    begin.frame_id = frame_id;
    begin.request_id = frame.job.request.request_id;
    begin.client_time_ns = frame.job.request.client_time_ns;
    begin.timestep = frame.job.timestep;
    begin.modification_count = frame.modification_count;
    for (const ViewSpec& view : frame.job.request.views) {
        const auto grid = encoder.grid(view);
        begin.views.push_back(FrameView{view, options_.background, grid.tiles_x, grid.tiles_y});
    }
    session.send(begin);
    std::uint32_t tiles = 0;
    std::size_t bytes = 0;
    const Rgba8 background = codec::to_rgba8(options_.background);
    for (std::size_t v = 0; v < frame.job.request.views.size(); ++v) {
        auto encoded = encoder.encode_view(begin.frame_id, frame.job.request.views[v], frame.colors[v].view(), frame.depths[v].view(), background);
        tiles += static_cast<std::uint32_t>(encoded.size());
        for (auto& tile : encoded) {
            bytes += header_size + codec::tile_fields_bytes + tile.data.size();
            session.send(std::move(tile));
        }
    }
    const double encode_ms = ms_since(start);
    session.send(FrameEnd{begin.frame_id, tiles, float(frame.render_ms - frame.composite_ms), float(frame.composite_ms), float(encode_ms)});
    std::lock_guard lock(mutex_);
    pacing_.frame_sent(bytes);
    ++counters_.frames_sent;
    counters_.frames_with_smaller_tiles += smaller;
    counters_.peak_queued_bytes = std::max(counters_.peak_queued_bytes, session.queued_bytes() + bytes);
    counters_.last_render_ms = frame.render_ms;
    counters_.last_encode_ms = encode_ms;
}

}  // namespace hrr::remote
