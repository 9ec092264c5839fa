#include "remote/server/render_server.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "protocol/codec/frame_decoder.hpp"

namespace hrr::remote {

using namespace protocol;
namespace asio = boost::asio;

RenderServer::RenderServer(Renderer& renderer, ServerOptions options)
    : renderer_(renderer),
      options_(std::move(options)),
      encode_pool_(options_.threads),
      render_thread_([this] { render_loop(); }),
      encode_thread_([this] { encode_loop(); }) {}

RenderServer::~RenderServer() {
    stop();
    if (render_thread_.joinable()) render_thread_.join();
    if (encode_thread_.joinable()) encode_thread_.join();
}

void RenderServer::stop() {
    requests_.close();
    rendered_.close();
    std::shared_ptr<Session> session;
    {
        std::lock_guard lock(mutex_);
        session = session_;
    }
    if (session) session->close(0);
}

ServerCounters RenderServer::counters() const {
    std::lock_guard lock(mutex_);
    ServerCounters c = counters_;
    c.requests_spoiled = requests_.spoiled();
    return c;
}

void RenderServer::serve(asio::ip::tcp::socket socket, bool accepted, std::shared_ptr<asio::ssl::context> tls) {
    SessionOptions o;
    const std::uint32_t caps = all_codecs_mask;
    o.hello = Hello{Role::server, 1, 1, caps, default_max_payload, options_.software};
    o.handshake_timeout = options_.handshake_timeout;
    o.idle_timeout = options_.idle_timeout;
    o.ping_interval = options_.ping_interval;
    auto session = Session::create(std::move(socket), std::move(tls), accepted, o);
    std::uint64_t generation = 0;
    {
        std::lock_guard lock(mutex_);
        if (session_ && session_->is_open()) {
            spdlog::warn("{}: refused: already serving {}", session->peer_address(), session_->peer_address());
            session->start();
            session->fail({ErrorCode::shutting_down, "this server is serving another display system"});
            return;
        }
        generation = ++generation_;
        session_ = session;
        ++counters_.clients_served;
    }
    requests_.reset();
    session->on_message([this](Session& s, Message&& m) { handle(s, std::move(m)); });
    session->on_closed([this, generation](Session& s, const CloseReason& why) {
        {
            std::lock_guard lock(mutex_);
            if (generation_ == generation) session_.reset();
        }
        spdlog::info("client {} gone{}{}", s.peer_address(), why.error ? ": " : "", why.error ? why.error->text : "");
        if (on_client_gone_) on_client_gone_(why);
    });
    spdlog::info("serving {}", session->peer_address());
    session->start();
}

void RenderServer::handle(Session& s, Message&& message) {
    if (std::holds_alternative<Hello>(message)) {
        const SceneInfo info = renderer_.scene_info();
        s.send(AnimationInfo{info.timestep_count, requests_.timestep()});
        for (const auto& [name, visible] : info.variants) s.send(VariantInfo{name, visible});
    } else if (auto* request = std::get_if<ViewRequest>(&message)) {
        std::uint64_t generation;
        {
            std::lock_guard lock(mutex_);
            generation = generation_;
        }
        requests_.push(std::move(*request), generation);
    } else if (auto* settings = std::get_if<CodecSettings>(&message)) {
        requests_.set_settings(*settings);
    } else if (auto* lights = std::get_if<Lights>(&message)) {
        requests_.set_lights(lights->lights);
    } else if (auto* animation = std::get_if<Animation>(&message)) {
        const SceneInfo info = renderer_.scene_info();
        const std::int32_t count = std::int32_t(std::max<std::uint32_t>(1, info.timestep_count));
        const std::int32_t wanted = animation->timestep < 0 ? requests_.timestep() : std::min(animation->timestep, count - 1);
        requests_.set_timestep(wanted);
        s.send(AnimationInfo{info.timestep_count, wanted});
    } else if (auto* variant = std::get_if<Variant>(&message)) {
        const SceneInfo info = renderer_.scene_info();
        const bool known = std::any_of(info.variants.begin(), info.variants.end(), [&](const auto& v) { return v.first == variant->name; });
        if (!known) {
            // Not fatal to the link: the client learns the real names from VARIANT_INFO.
            spdlog::warn("{}: VARIANT '{}' does not exist; ignored", s.peer_address(), variant->name);
            return;
        }
        requests_.set_variant(variant->name, variant->visible);
        s.send(VariantInfo{variant->name, variant->visible});
    } else if (std::holds_alternative<BoundsRequest>(message)) {
        const SceneInfo info = renderer_.scene_info();
        s.send(Bounds{info.center, info.radius, info.modification_count});
    }
}

void RenderServer::render_loop() {
    while (auto job = requests_.next()) {
        for (const auto& [name, visible] : job->variant_changes) renderer_.set_variant_visible(name, visible);
        const auto start = std::chrono::steady_clock::now();
        RenderedFrame frame;
        frame.generation = job->generation;
        bool ok = true;
        for (const ViewSpec& view : job->request.views) {
            frame.colors.emplace_back(view.width, view.height);
            frame.depths.emplace_back(view.width, view.height);
            try {
                renderer_.render(view, job->timestep, job->lights, options_.background, frame.colors.back().view(),
                                 frame.depths.back().view());
                frame.composite_ms += renderer_.last_composite_ms();
            } catch (const std::exception& e) {
                // A request the renderer cannot honour must not kill the server: the client is told.
                spdlog::error("render of view {} failed: {}", view.view_id, e.what());
                ok = false;
                break;
            }
        }
        frame.render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        frame.job = std::move(*job);
        if (!ok) {
            std::lock_guard lock(mutex_);
            if (session_ && generation_ == frame.generation) session_->fail({ErrorCode::value_out_of_range, "the renderer refused this view"});
            continue;
        }
        if (!rendered_.push(std::move(frame))) return;
    }
}

void RenderServer::encode_loop() {
    std::uint64_t encoder_generation = 0;
    std::uint64_t frame_id = 0;
    std::unique_ptr<codec::FrameEncoder> encoder;
    while (auto frame = rendered_.pop()) {
        std::shared_ptr<Session> session;
        {
            std::lock_guard lock(mutex_);
            if (generation_ == frame->generation) session = session_;
        }
        if (!session || !session->is_open()) continue;  // its client is gone: nobody to send it to
        if (!encoder || encoder_generation != frame->generation) {
            // A new client starts with no "previous frame": nothing can be UNCHANGED for it.
            encoder = std::make_unique<codec::FrameEncoder>(encode_pool_);
            encoder_generation = frame->generation;
            frame_id = 0;
        }
        const auto start = std::chrono::steady_clock::now();
        encoder->set_settings(frame->job.settings, options_.entropy_level);
        FrameBegin begin;
        begin.frame_id = ++frame_id;
        begin.request_id = frame->job.request.request_id;
        begin.client_time_ns = frame->job.request.client_time_ns;
        begin.timestep = frame->job.timestep;
        begin.modification_count = renderer_.scene_info().modification_count;
        for (const ViewSpec& view : frame->job.request.views) {
            const auto grid = encoder->grid(view);
            begin.views.push_back(FrameView{view, options_.background, grid.tiles_x, grid.tiles_y});
        }
        session->send(begin);
        std::uint32_t tiles = 0;
        const Rgba8 background = codec::to_rgba8(options_.background);
        for (std::size_t v = 0; v < frame->job.request.views.size(); ++v) {
            auto encoded = encoder->encode_view(begin.frame_id, frame->job.request.views[v], frame->colors[v].view(),
                                                frame->depths[v].view(), background);
            tiles += static_cast<std::uint32_t>(encoded.size());
            for (auto& tile : encoded) session->send(std::move(tile));
        }
        const double encode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        session->send(FrameEnd{begin.frame_id, tiles, float(frame->render_ms - frame->composite_ms), float(frame->composite_ms),
                               float(encode_ms)});
        std::lock_guard lock(mutex_);
        ++counters_.frames_sent;
        counters_.last_render_ms = frame->render_ms;
        counters_.last_encode_ms = encode_ms;
    }
}

}  // namespace hrr::remote
