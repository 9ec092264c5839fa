#include "tools/probe/probe_client.hpp"

#include <cmath>
#include <cstdio>

#include "common/image/png_writer.hpp"
#include "common/math/camera.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/frame_decoder.hpp"

namespace hrr::probe {

using namespace protocol;

namespace {
std::uint64_t now_ns() {
    return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}
}  // namespace

void ProbeClient::on_message(Session& s, Message&& m) {
    if (auto* h = std::get_if<Hello>(&m)) {
        std::printf("connected to %s (%s), codecs 0x%02x\n", s.peer_address().c_str(), h->software.c_str(), h->codec_caps);
        // Ask only for what this server can encode; fall back to the lossless codecs every server has.
        CodecSettings settings = options_.settings;
        auto can = [&](Codec codec) { return (h->codec_caps & (1u << unsigned(codec))) != 0; };
        if (!can(settings.color_codec)) {
            std::printf("server cannot encode %s: asking for RGBA8\n", to_string(settings.color_codec));
            settings.color_codec = Codec::rgba8;
        }
        if (!can(settings.depth_codec)) {
            std::printf("server cannot encode %s: asking for F32\n", to_string(settings.depth_codec));
            settings.depth_codec = Codec::f32;
        }
        s.send(settings);
        s.send(Lights{});  // count 0: the server's default, a light at the head
        s.send(Animation{0});
        s.send(BoundsRequest{});  // the orbit starts once the bounds are known
    } else if (auto* b = std::get_if<Bounds>(&m)) {
        std::printf("bounds: centre (%g, %g, %g), radius %g\n", b->center[0], b->center[1], b->center[2], b->radius);
        bounds_ = *b;
        if (bounds_.radius <= 0) bounds_.radius = 1;
        if (next_request_ == 0) send_request(s);
    } else if (auto* a = std::get_if<AnimationInfo>(&m)) {
        std::printf("animation: %u timesteps, current %d\n", a->timestep_count, a->current);
    } else if (auto* v = std::get_if<VariantInfo>(&m)) {
        // A scene may have dozens of parts: name the first few, count the rest.
        if (++variants_seen_ <= 3) std::printf("variant '%s' %s\n", v->name.c_str(), v->visible ? "visible" : "hidden");
        else if (variants_seen_ == 4) std::printf("(further variants are counted, not listed)\n");
    } else if (auto* p = std::get_if<ParameterInfo>(&m)) {
        if (p->parameter_count > 0 && p->parameter_id < 8)
            std::printf("parameter '%s' (%s) of %u\n", p->name.c_str(), to_string(p->kind), unsigned(p->parameter_count));
    } else if (auto* fb = std::get_if<FrameBegin>(&m)) {
        frame_ = *fb;
        tiles_.clear();
    } else if (auto* t = std::get_if<Tile>(&m)) {
        tiles_.push_back(std::move(*t));
    } else if (auto* fe = std::get_if<FrameEnd>(&m)) {
        finish_frame(s, *fe);
    }
}

void ProbeClient::send_request(Session& s) {
    ViewRequest r;
    r.request_id = ++next_request_;
    r.client_time_ns = now_ns();
    r.timestep = static_cast<std::int32_t>(next_request_ - 1);  // the animation advances with the orbit
    const double distance = 2.6 * bounds_.radius;
    for (int v = 0; v < options_.views; ++v) {
        // An orbit 10° a frame; further views look from further round, alternating the depth convention.
        const double angle = (10.0 * double(next_request_ - 1) + 360.0 * v / options_.views) * M_PI / 180.0;
        const math::Vec3 centre = bounds_.center;
        const math::Vec3 eye{centre[0] - distance * std::cos(angle), centre[1] - distance * std::sin(angle), centre[2] + 0.5 * distance};
        ViewSpec spec;
        spec.view_id = static_cast<std::uint16_t>(v);
        spec.width = options_.width;
        spec.height = options_.height;
        spec.view = math::look_at(eye, centre, {0, 0, 1});
        spec.projection = math::perspective(45.0, double(spec.width) / spec.height, 0.01 * bounds_.radius, 20 * bounds_.radius);
        if (v % 2 == 1) {
            spec.depth_convention = DepthConvention::reversed;
            spec.depth_range = DepthRange::zero_to_one;
            spec.projection = math::reversed_depth(spec.projection);
        }
        r.views.push_back(spec);
    }
    s.send(std::move(r));
}

void ProbeClient::finish_frame(Session& s, const FrameEnd& end) {
    if (!frame_) return;
    const double latency = double(now_ns() - frame_->client_time_ns) / 1e6;
    std::size_t bytes = 0, flagged = 0;
    for (const Tile& t : tiles_) {
        bytes += t.data.size();
        flagged += t.tile_flags != 0;
    }
    std::map<std::uint16_t, codec::ViewTarget> targets;
    for (const FrameView& fv : frame_->views) {
        auto& b = buffers_[fv.spec.view_id];
        if (b.color.width() != fv.spec.width || b.color.height() != fv.spec.height || b.convention != fv.spec.depth_convention)
            b = ViewBuffers{Image<Rgba8>(fv.spec.width, fv.spec.height), Image<float>(fv.spec.width, fv.spec.height), fv.spec.depth_convention};
        targets[fv.spec.view_id] = codec::ViewTarget{b.color.view(), b.depth.view(), fv.spec.depth_convention, codec::to_rgba8(fv.background)};
    }
    const auto start = std::chrono::steady_clock::now();
    const auto error = codec::decode_tiles(pool_, tiles_, [&](std::uint16_t id) {
        auto it = targets.find(id);
        return it == targets.end() ? nullptr : &it->second;
    });
    const double decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (error) {
        report_.decode_error = error;
        std::fprintf(stderr, "frame %llu does not decode: %s\n", static_cast<unsigned long long>(end.frame_id), error->text.c_str());
        s.fail(*error);
        return;
    }
    ++report_.frames;
    report_.latency_sum_ms += latency;
    report_.tile_bytes += bytes;
    if (report_.frames == 0 && variants_seen_ > 3) std::printf("%d variants in all\n", variants_seen_);
    std::printf("frame %3llu: %zu view(s), %4zu tiles (%zu left out), %8.1f kB, latency %7.2f ms "
                "(server: render %.1f, composite %.1f, encode %.1f ms; decode here %.1f ms)\n",
                static_cast<unsigned long long>(end.frame_id), frame_->views.size(), tiles_.size(), flagged, double(bytes) / 1e3, latency,
                end.render_ms, end.composite_ms, end.encode_ms, decode_ms);
    if (options_.png_dir) {
        for (const FrameView& fv : frame_->views) {
            const auto& b = buffers_[fv.spec.view_id];
            const auto stem = options_.png_dir->string() + "/frame" + std::to_string(end.frame_id) + "-view" + std::to_string(fv.spec.view_id);
            write_png(stem + "-color.png", b.color.view());
            write_depth_png(stem + "-depth.png", b.depth.view(), codec::far_depth(fv.spec.depth_convention));
        }
    }
    std::fflush(stdout);
    frame_.reset();
    if (report_.frames < options_.frames) send_request(s);
    else s.close();
}

}  // namespace hrr::probe
