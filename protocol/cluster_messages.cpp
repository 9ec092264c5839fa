#include "protocol/cluster_messages.hpp"

#include <cmath>

#include "protocol/message_codec.hpp"
#include "protocol/wire_format.hpp"

namespace hrr::protocol::cluster {

namespace {

ProtocolError malformed(const std::string& what) { return {ErrorCode::malformed_payload, "cluster message: " + what}; }

void wrapped(WireWriter& w, const Message& m, std::vector<std::uint8_t>& out) {
    std::vector<std::uint8_t> payload;
    if (auto error = encode_payload(m, payload)) throw std::invalid_argument("cluster message: " + error->text);
    w.u32(static_cast<std::uint32_t>(payload.size()));
    out.insert(out.end(), payload.begin(), payload.end());
}

template <class T>
Result<T> unwrapped(WireReader& r, MessageType type) {
    const std::uint32_t size = r.u32();
    const auto payload = r.bytes(size);
    if (!r.ok() || r.remaining() != 0) return malformed("size does not match the bytes");
    auto message = decode_payload(type, payload);
    if (!message) return message.error();
    return std::get<T>(std::move(message.value()));
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

std::vector<std::uint8_t> encode(const ClusterMessage& message) {
    std::vector<std::uint8_t> out;
    WireWriter w(out);
    std::visit(
        [&](const auto& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, FrameViews>) {
                w.u8(std::uint8_t(Kind::frame_views));
                w.u64(m.frame);
                wrapped(w, m.begin, out);
            } else if constexpr (std::is_same_v<T, FrameTile>) {
                w.u8(std::uint8_t(Kind::tile));
                w.u64(m.frame);
                wrapped(w, m.tile, out);
            } else if constexpr (std::is_same_v<T, FrameMark>) {
                w.u8(std::uint8_t(Kind::frame_mark));
                w.u64(m.frame);
                w.u32(m.tiles);
            } else if constexpr (std::is_same_v<T, PoseTick>) {
                w.u8(std::uint8_t(Kind::pose_tick));
                w.u64(m.tick);
                w.u64(m.sent_ns);
                for (double v : m.head) w.f64(v);
                w.u8(m.flags);
            } else if constexpr (std::is_same_v<T, Stop>) {
                w.u8(std::uint8_t(Kind::stop));
            } else {
                w.u8(std::uint8_t(Kind::node_stats));
                w.u32(m.rank);
                w.f64(m.local_fps);
                w.u64(m.swaps);
                w.u64(m.presented_frame);
                w.u64(m.late_swaps);
                w.f64(m.reprojection_ms);
                w.f64(m.hole_fraction);
            }
        },
        message);
    return out;
}

Result<ClusterMessage> decode(std::span<const std::uint8_t> bytes) {
    if (bytes.size() > max_cluster_message) return ProtocolError{ErrorCode::payload_too_large, "cluster message over its limit"};
    WireReader r(bytes);
    const auto kind = static_cast<Kind>(r.u8());
    if (!r.ok()) return malformed("empty");
    auto exactly = [&]() { return r.ok() && r.remaining() == 0; };
    switch (kind) {
        case Kind::frame_views: {
            FrameViews m;
            m.frame = r.u64();
            auto begin = unwrapped<FrameBegin>(r, MessageType::frame_begin);
            if (!begin) return begin.error();
            m.begin = std::move(begin.value());
            return ClusterMessage(std::move(m));
        }
        case Kind::tile: {
            FrameTile m;
            m.frame = r.u64();
            auto tile = unwrapped<Tile>(r, MessageType::tile);
            if (!tile) return tile.error();
            m.tile = std::move(tile.value());
            return ClusterMessage(std::move(m));
        }
        case Kind::frame_mark: {
            FrameMark m;
            m.frame = r.u64();
            m.tiles = r.u32();
            if (!exactly()) return malformed("frame_mark of the wrong size");
            return ClusterMessage(m);
        }
        case Kind::pose_tick: {
            PoseTick m;
            m.tick = r.u64();
            m.sent_ns = r.u64();
            for (double& v : m.head) v = r.f64();
            m.flags = r.u8();
            if (!exactly()) return malformed("pose_tick of the wrong size");
            if (!math::all_finite(m.head)) return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: head pose not finite"};
            return ClusterMessage(m);
        }
        case Kind::stop:
            if (!exactly()) return malformed("stop with a payload");
            return ClusterMessage(Stop{});
        case Kind::node_stats: {
            NodeStats m;
            m.rank = r.u32();
            m.local_fps = r.f64();
            m.swaps = r.u64();
            m.presented_frame = r.u64();
            m.late_swaps = r.u64();
            m.reprojection_ms = r.f64();
            m.hole_fraction = r.f64();
            if (!exactly()) return malformed("node_stats of the wrong size");
            if (!finite(m.local_fps) || !finite(m.reprojection_ms) || !finite(m.hole_fraction) || m.local_fps < 0 ||
                m.reprojection_ms < 0 || m.hole_fraction < 0 || m.hole_fraction > 1)
                return ProtocolError{ErrorCode::value_out_of_range, "node_stats: a figure out of range"};
            return ClusterMessage(m);
        }
    }
    return ProtocolError{ErrorCode::value_out_of_range, "cluster message of unknown kind " + std::to_string(int(kind))};
}

}  // namespace hrr::protocol::cluster
