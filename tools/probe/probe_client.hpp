#pragma once
// The probe's client side: asks a server for an orbit of views around the
// scene's bounds, decodes every frame (any codec), and reports per frame its
// tiles, bytes and request-to-frame latency; optionally writes each view's
// colour and depth as PNG.

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "gateway/codec_settings.hpp"
#include "protocol/session.hpp"

namespace hrr::probe {

struct ClientOptions {
    int frames = 5;
    int views = 1;
    std::uint16_t width = 640;
    std::uint16_t height = 480;
    // What a display system asks for by default: the gateway's, from the config's defaults.
    protocol::CodecSettings settings = gateway::display_codec_settings();
    std::optional<std::filesystem::path> png_dir;
};

struct ClientReport {
    int frames = 0;
    double latency_sum_ms = 0;
    std::uint64_t tile_bytes = 0;
    std::optional<protocol::ProtocolError> decode_error;
};

class ProbeClient {
public:
    ProbeClient(ClientOptions options, ThreadPool& pool) : options_(std::move(options)), pool_(pool) {}
    void on_message(protocol::Session& session, protocol::Message&& message);
    const ClientReport& report() const { return report_; }

private:
    struct ViewBuffers {
        Image<Rgba8> color;
        Image<float> depth;
        protocol::DepthConvention convention;
    };
    void send_request(protocol::Session& session);
    void finish_frame(protocol::Session& session, const protocol::FrameEnd& end);

    ClientOptions options_;
    ThreadPool& pool_;
    ClientReport report_;
    std::uint64_t next_request_ = 0;
    int variants_seen_ = 0;
    protocol::Bounds bounds_{{0, 0, 0}, 1.0, 0};
    std::optional<protocol::FrameBegin> frame_;
    std::vector<protocol::Tile> tiles_;
    std::map<std::uint16_t, ViewBuffers> buffers_;  // kept across frames: UNCHANGED tiles rely on them
};

}  // namespace hrr::probe
