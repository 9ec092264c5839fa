#include "protocol/cluster_messages.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "protocol/message_codec.hpp"
#include "protocol/wire_format.hpp"

namespace hrr::protocol::cluster {

namespace {

ProtocolError malformed(const std::string& what) { return {ErrorCode::malformed_payload, "cluster message: " + what}; }

// u32 size, then the HRR/1 payload, encoded in place: a tile's pixels are copied once, into `out`.
template <class M>
void wrapped(const M& m, std::vector<std::uint8_t>& out) {
    const std::size_t size_at = out.size();
    WireWriter(out).u32(0);
    if (auto error = encode_payload(m, out)) throw std::invalid_argument("cluster message: " + error->text);
    const std::size_t payload = out.size() - size_at - 4;
    for (std::size_t i = 0; i < 4; ++i) out[size_at + i] = std::uint8_t(payload >> (8 * i));  // little-endian, as WireWriter::u32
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

bool valid_screen_name(std::string_view name) {
    if (name.empty() || name.size() > max_screen_name) return false;
    for (char c : name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
    return true;
}

bool valid_menu_text(std::string_view text) {
    return text.size() <= max_menu_label && std::all_of(text.begin(), text.end(), [](char c) { return c >= 0x20 && c <= 0x7e; });
}

void encode_menu(const MenuShown& menu, WireWriter& w) {
    if (menu.entries.size() > max_menu_entries) throw std::invalid_argument("pose_tick: a menu of more than 32 entries");
    if (menu.highlighted && *menu.highlighted >= menu.entries.size()) throw std::invalid_argument("pose_tick: the menu highlights no entry of its own");
    if (!valid_menu_text(menu.title)) throw std::invalid_argument("pose_tick: a menu title that is not menu_text()");
    for (double v : menu.panel_to_room) w.f64(v);
    w.u8(menu.highlighted ? std::uint8_t(*menu.highlighted) : 255);
    w.u8(menu.cursor ? 1 : 0);
    w.f64(menu.cursor ? (*menu.cursor)[0] : 0.0);
    w.f64(menu.cursor ? (*menu.cursor)[1] : 0.0);
    w.string(menu.title);
    w.u8(std::uint8_t(menu.entries.size()));
    for (const MenuEntryShown& e : menu.entries) {
        if (!valid_menu_text(e.label)) throw std::invalid_argument("pose_tick: a menu label that is not menu_text()");
        w.u8(std::uint8_t((e.toggle ? 1 : 0) | (e.on ? 2 : 0)));
        w.string(e.label);
    }
}

Result<MenuShown> decode_menu(WireReader& r) {
    MenuShown m;
    for (double& v : m.panel_to_room) v = r.f64();
    const std::uint8_t highlighted = r.u8();
    const std::uint8_t has_cursor = r.u8();
    const double x = r.f64(), y = r.f64();
    m.title = r.string();
    const std::uint8_t count = r.u8();
    if (!r.ok()) return malformed("pose_tick: a menu cut short");
    if (!math::all_finite(m.panel_to_room) || math::is_singular(m.panel_to_room))
        return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: the menu's panel_to_room not finite or singular"};
    if (has_cursor > 1 || !std::isfinite(x) || !std::isfinite(y))
        return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: the menu's cursor flag is not 0 or 1, or its point not finite"};
    if (has_cursor) m.cursor = std::array<double, 2>{x, y};
    if (count > max_menu_entries) return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: a menu of more than 32 entries"};
    if (!valid_menu_text(m.title)) return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: a menu title of other than printable ASCII"};
    for (std::uint8_t i = 0; i < count; ++i) {
        const std::uint8_t flags = r.u8();
        MenuEntryShown e{r.string(), (flags & 1) != 0, (flags & 2) != 0};
        if (!r.ok()) return malformed("pose_tick: a menu entry cut short");
        if (flags > 3 || !valid_menu_text(e.label))
            return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: a menu entry's flags or label out of range"};
        m.entries.push_back(std::move(e));
    }
    if (highlighted != 255 && highlighted >= count)
        return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: the menu highlights an entry it does not have"};
    if (highlighted != 255) m.highlighted = highlighted;
    return m;
}

// PNG's signature: a screen image is a PNG or nothing.
constexpr std::uint8_t png_signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

}  // namespace

std::string menu_text(std::string_view text) {
    std::string out;
    for (char c : text) out.push_back(c >= 0x20 && c <= 0x7e ? c : '?');
    if (out.size() > max_menu_label) out = out.substr(0, max_menu_label - 3) + "...";
    return out;
}

std::vector<std::uint8_t> encode(const ClusterMessage& message) {
    std::vector<std::uint8_t> out;
    WireWriter w(out);
    std::visit(
        [&](const auto& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, FrameViews>) {
                w.u8(std::uint8_t(Kind::frame_views));
                w.u64(m.frame);
                w.u8(m.screen_views ? 1 : 0);
                w.u64(m.keeps_from);
                wrapped(m.begin, out);
            } else if constexpr (std::is_same_v<T, FrameTile>) {
                out = encode_tile_head(m.frame, m.tile);
                w.bytes(m.tile.data);
            } else if constexpr (std::is_same_v<T, FrameMark>) {
                w.u8(std::uint8_t(Kind::frame_mark));
                w.u64(m.frame);
                w.u32(m.tiles);
            } else if constexpr (std::is_same_v<T, PoseTick>) {
                w.u8(std::uint8_t(Kind::pose_tick));
                w.u64(m.tick);
                w.u64(m.sent_ns);
                for (double v : m.head) w.f64(v);
                w.f64(m.eye_separation_m);
                w.u8(m.flags);
                for (double v : m.model) w.f64(v);
                for (double v : m.wand) w.f64(v);
                for (double v : m.clip_plane) w.f64(v);
                w.u8(m.menu ? 1 : 0);
                if (m.menu) encode_menu(*m.menu, w);
            } else if constexpr (std::is_same_v<T, Stop>) {
                w.u8(std::uint8_t(Kind::stop));
            } else if constexpr (std::is_same_v<T, Swapped>) {
                w.u8(std::uint8_t(Kind::swapped));
                w.u32(m.rank);
                w.u64(m.tick);
            } else if constexpr (std::is_same_v<T, ScreenImage>) {
                if (!valid_screen_name(m.screen)) throw std::invalid_argument("screen_image: not a screen name: '" + m.screen + "'");
                if (1 + 4 + 2 + m.screen.size() + 4 + m.png.size() > max_cluster_message)
                    throw std::invalid_argument("screen_image: over the message limit (a node refuses nothing it could not decode)");
                w.u8(std::uint8_t(Kind::screen_image));
                w.u32(m.rank);
                w.string(m.screen);
                w.u32(std::uint32_t(m.png.size()));
                w.bytes(m.png);
            } else {
                w.u8(std::uint8_t(Kind::node_stats));
                w.u32(m.rank);
                w.f64(m.local_fps);
                w.u64(m.swaps);
                w.u64(m.presented_frame);
                w.u64(m.late_swaps);
                w.f64(m.reprojection_ms);
                w.f64(m.hole_fraction);
                w.u32(m.frames_held);
                w.u64(m.bytes_held);
                w.u64(m.frames_lost);
            }
        },
        message);
    return out;
}

std::vector<std::uint8_t> encode_tile_head(std::uint64_t frame, const Tile& tile) {
    std::vector<std::uint8_t> out;
    out.reserve(tile_head_size);
    WireWriter w(out);
    w.u8(std::uint8_t(Kind::tile));
    w.u64(frame);
    w.u32(static_cast<std::uint32_t>(tile_fixed_size + tile.data.size()));
    if (auto error = encode_tile_fixed(tile, out)) throw std::invalid_argument("cluster message: " + error->text);
    return out;
}

Result<TileHead> decode_tile_head(std::span<const std::uint8_t> bytes) {
    if (bytes.size() != tile_head_size) return malformed("tile head of " + std::to_string(bytes.size()) + " bytes");
    WireReader r(bytes);
    if (static_cast<Kind>(r.u8()) != Kind::tile) return malformed("a tile head of another kind");
    TileHead head;
    head.frame = r.u64();
    const std::uint32_t size = r.u32();
    auto part = decode_tile_fixed(r.bytes(tile_fixed_size));
    if (!part) return part.error();
    head.part = std::move(part.value());
    if (std::uint64_t{size} != tile_fixed_size + std::uint64_t{head.part.data_size}) return malformed("tile size does not match its data_size");
    if (tile_head_size - tile_fixed_size + std::uint64_t{size} > max_cluster_message)
        return ProtocolError{ErrorCode::payload_too_large, "tile over the cluster's limit"};
    // What can be judged before the data is allocated and received; the rest once it is there.
    if (head.part.tile.tile_flags != 0 && head.part.data_size != 0) return ProtocolError{ErrorCode::value_out_of_range, "flagged TILE carries data"};
    return head;
}

Result<FrameTile> with_data(TileHead&& head, TileBytes&& data) {
    auto tile = protocol::with_data(std::move(head.part), std::move(data));
    if (!tile) return tile.error();
    return FrameTile{head.frame, std::move(tile.value())};
}

std::optional<std::span<const std::uint8_t>> tile_message_in_place(std::uint64_t frame, const Tile& tile) {
    const auto head = encode_tile_head(frame, tile);
    if (tile.data.empty()) return std::nullopt;
    // The head ends where the data begin: the room's last bytes.
    const auto room = tile.data.room().last(tile_head_size);
    if (room[0] == 0) std::ranges::copy(head, room.begin());  // a room starts zeroed: no head yet
    else if (!std::ranges::equal(head, room)) return std::nullopt;
    return std::span<const std::uint8_t>(room.data(), tile_head_size + tile.data.size());
}

std::optional<TileReception> receive_in_place(std::size_t message_size) {
    if (message_size <= tile_head_size) return std::nullopt;
    TileReception r;
    r.data.resize(message_size - tile_head_size);  // unset: MPI fills it
    r.message = {r.data.room().last(tile_head_size).data(), message_size};
    return r;
}

Result<ClusterMessage> decode_in_place(TileReception&& received) {
    if (received.message.size() != tile_head_size + received.data.size() || received.message.size() > max_cluster_message)
        return malformed("a message received in place of " + std::to_string(received.message.size()) + " bytes");
    if (kind_of(received.message) != Kind::tile) return decode(received.message);
    auto head = decode_tile_head(received.message.first(tile_head_size));
    if (!head) return head.error();
    auto tile = with_data(std::move(head.value()), std::move(received.data));
    if (!tile) return tile.error();
    return ClusterMessage(std::move(tile.value()));
}

std::optional<Kind> kind_of(std::span<const std::uint8_t> bytes) {
    if (bytes.empty() || bytes[0] < std::uint8_t(Kind::frame_views) || bytes[0] > std::uint8_t(Kind::swapped)) return std::nullopt;
    return static_cast<Kind>(bytes[0]);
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
            const std::uint8_t screen_views = r.u8();
            if (r.ok() && screen_views > 1) return ProtocolError{ErrorCode::value_out_of_range, "frame_views: screen_views is not 0 or 1"};
            m.screen_views = screen_views == 1;
            m.keeps_from = r.u64();
            if (r.ok() && m.keeps_from >= m.frame && m.keeps_from != 0)
                return ProtocolError{ErrorCode::value_out_of_range, "frame_views: frame " + std::to_string(m.frame) + " keeps pixels of frame " +
                                                                        std::to_string(m.keeps_from) + ", not an earlier one"};
            auto begin = unwrapped<FrameBegin>(r, MessageType::frame_begin);
            if (!begin) return begin.error();
            m.begin = std::move(begin.value());
            return ClusterMessage(std::move(m));
        }
        case Kind::tile: {
            if (bytes.size() < tile_head_size) return malformed("tile shorter than its head");
            auto head = decode_tile_head(bytes.first(tile_head_size));
            if (!head) return head.error();
            const auto data = bytes.subspan(tile_head_size);
            auto tile = with_data(std::move(head.value()), TileBytes(data.begin(), data.end()));
            if (!tile) return tile.error();
            return ClusterMessage(std::move(tile.value()));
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
            m.eye_separation_m = r.f64();
            m.flags = r.u8();
            for (double& v : m.model) v = r.f64();
            for (double& v : m.wand) v = r.f64();
            for (double& v : m.clip_plane) v = r.f64();
            const std::uint8_t menu = r.u8();
            if (r.ok() && menu > 1) return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: menu shown is not 0 or 1"};
            if (r.ok() && menu == 1) {
                auto shown = decode_menu(r);
                if (!shown) return shown.error();
                m.menu = std::move(shown.value());
            }
            if (!exactly()) return malformed("pose_tick of the wrong size");
            if (!math::all_finite(m.head) || !math::all_finite(m.wand))
                return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: head or wand pose not finite"};
            // The nodes plan their views with this model: a singular one would make every view singular.
            if (!math::all_finite(m.model) || math::is_singular(m.model))
                return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: model not finite or singular"};
            for (double v : m.clip_plane)
                if (!std::isfinite(v)) return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: clip plane not finite"};
            if (!(m.eye_separation_m >= 0 && m.eye_separation_m <= 1))
                return ProtocolError{ErrorCode::value_out_of_range, "pose_tick: eye separation not in 0..1 m"};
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
            m.frames_held = r.u32();
            m.bytes_held = r.u64();
            m.frames_lost = r.u64();
            if (!exactly()) return malformed("node_stats of the wrong size");
            if (!finite(m.local_fps) || !finite(m.reprojection_ms) || !finite(m.hole_fraction) || m.local_fps < 0 ||
                m.reprojection_ms < 0 || m.hole_fraction < 0 || m.hole_fraction > 1)
                return ProtocolError{ErrorCode::value_out_of_range, "node_stats: a figure out of range"};
            return ClusterMessage(m);
        }
        case Kind::screen_image: {
            ScreenImage m;
            m.rank = r.u32();
            m.screen = r.string();
            const std::uint32_t size = r.u32();
            if (!r.ok() || size != r.remaining()) return malformed("screen_image: the PNG's size does not match the bytes");
            const auto png = r.bytes(size);
            if (!valid_screen_name(m.screen)) return ProtocolError{ErrorCode::value_out_of_range, "screen_image: not a screen name"};
            if (png.size() < sizeof png_signature || !std::equal(std::begin(png_signature), std::end(png_signature), png.begin()))
                return malformed("screen_image: not a PNG");
            m.png.assign(png.begin(), png.end());
            return ClusterMessage(std::move(m));
        }
        case Kind::swapped: {
            Swapped m;
            m.rank = r.u32();
            m.tick = r.u64();
            if (!exactly()) return malformed("swapped of the wrong size");
            return ClusterMessage(m);
        }
    }
    return ProtocolError{ErrorCode::value_out_of_range, "cluster message of unknown kind " + std::to_string(int(kind))};
}

}  // namespace hrr::protocol::cluster
