#pragma once
// What the gateway (MPI rank 0) and the display nodes say to each other over
// MPI (DESIGN.md: tiles, frame-completion marks, pose ticks). Frame views and
// tiles travel as the HRR/1 messages they arrived as (FRAME_BEGIN, TILE), so
// one codec and one set of validation rules serve the link and the cluster;
// the rest are small messages of their own. Little-endian, field by field,
// like HRR/1; a node trusts no more of these bytes than the link's.
//
// A frame is its views, its tiles and its mark, in that order. Frame numbers
// count complete frames (CONFIG.md §5), so a frame the link cut off passes its
// number on: views of a number that came before start that frame again, and
// whatever of it came earlier is discarded.
//
//   u8 kind, then
//   frame_views: u64 frame (the gateway's number), u8 screen_views (1: view i is screen i's own,
//                the `screens` layout; 0: any view may show on any screen), u64 keeps_from (0: the
//                frame before; else an earlier frame), u32 size, FRAME_BEGIN payload
//   tile:        u64 frame, u32 size, TILE payload (over MPI one message, its data in place: see below)
//   frame_mark:  u64 frame, u32 tiles (TILE messages this node got for it)
//   pose_tick:   u64 tick, u64 sent_ns, f64[16] head, f64 eye_separation_m, u8 flags (bit 0 link up,
//                bit 1 pose stale, bit 2 wand tracked), f64[16] model (N · scene.to_room, CONFIG.md §4a:
//                every view's model, the running scene.to_room under the wand's navigation), f64[16] wand
//                (its pointer in the room), f64[4]
//                clip_plane (room coordinates, a·x + b·y + c·z + d <= 0 kept; all 0: none), u8 menu shown (0/1),
//                then when shown: f64[16] panel_to_room, u8 highlighted entry (255: none), u8 cursor on the
//                panel (0/1), f64 x, f64 y (panel coordinates), u16 title length, title, u8 entries, each:
//                u8 flags (bit 0 a toggle, bit 1 on), u16 label length, label (labels and title: printable
//                ASCII, at most max_menu_label bytes)
//   stop:        nothing
//   node_stats:  u32 rank, f64 local_fps, u64 swaps, u64 presented_frame, u64 late_swaps,
//                f64 reprojection_ms, f64 hole_fraction
//   screen_image: u32 rank, u16 name length, name, u32 png size, PNG bytes (a screen's last
//                presented image, for the status endpoint's /snapshot/<screen>.png)
//   swapped:     u32 rank, u64 tick (a node swapped images drawn for a tick whose head, model or drawn wand
//                moved: the end of /status motion_to_photon_ms)

#include <cstdint>
#include <optional>
#include <string_view>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "protocol/message_codec.hpp"
#include "protocol/messages.hpp"
#include "protocol/result.hpp"

namespace hrr::protocol::cluster {

enum class Kind : std::uint8_t { frame_views = 1, tile = 2, frame_mark = 3, pose_tick = 4, stop = 5, node_stats = 6, screen_image = 7, swapped = 8 };

struct FrameViews {
    std::uint64_t frame = 0;
    FrameBegin begin;
    bool screen_views = true;  // as the frame's request was planned: the layout may change while frames are on their way
    // The frame whose pixels this one's UNCHANGED tiles keep, where that is not the one before it (0): the
    // frames between went to no node (a node's queue was full), and the gateway resent what they changed.
    std::uint64_t keeps_from = 0;
};
struct FrameTile {
    std::uint64_t frame = 0;
    Tile tile;
};
struct FrameMark {
    std::uint64_t frame = 0;
    std::uint32_t tiles = 0;
};
namespace tick_flag {
constexpr std::uint8_t link_up = 1u << 0;
constexpr std::uint8_t pose_stale = 1u << 1;
constexpr std::uint8_t wand_tracked = 1u << 2;
}  // namespace tick_flag
// The wand's menu as it stands (views/menu_panel.hpp places it; the gateway decides what it offers).
constexpr std::size_t max_menu_entries = 32;
constexpr std::size_t max_menu_label = 64;
struct MenuEntryShown {
    std::string label;
    bool toggle = false;  // shows a box, ticked when `on`
    bool on = false;
    bool operator==(const MenuEntryShown&) const = default;
};
struct MenuShown {
    Mat4 panel_to_room = math::identity();
    std::string title;
    std::vector<MenuEntryShown> entries;
    std::optional<std::size_t> highlighted;           // the entry the wand's ray is on
    std::optional<std::array<double, 2>> cursor;      // where it meets the panel
    bool operator==(const MenuShown&) const = default;
};
// Printable ASCII of at most max_menu_label bytes: what a node draws of any text (others become '?', longer ends in "...").
std::string menu_text(std::string_view text);
struct PoseTick {
    std::uint64_t tick = 0;
    std::uint64_t sent_ns = 0;
    Mat4 head = math::identity();
    double eye_separation_m = 0.065;  // the running display.eye_separation_m (SIGHUP and POST /settings change it)
    std::uint8_t flags = 0;
    // The tick's N · scene.to_room: the nodes draw with it, whatever the frame was rendered for, and a
    // scene.to_room that SIGHUP or POST changed reaches them with it.
    Mat4 model = math::identity();
    Mat4 wand = math::identity();        // meaningful with tick_flag::wand_tracked
    // The remote's clip_plane as the gateway wants it now, in the room: the nodes hide what it cuts
    // away before the remote's next frame shows the cut.
    std::array<double, 4> clip_plane{};
    std::optional<MenuShown> menu{};  // while the menu is open
};
struct Stop {};
struct NodeStats {
    std::uint32_t rank = 0;
    double local_fps = 0;
    std::uint64_t swaps = 0;
    std::uint64_t presented_frame = 0;
    std::uint64_t late_swaps = 0;
    double reprojection_ms = 0;
    double hole_fraction = 0;
    std::uint32_t frames_held = 0;  // in its FrameStore (complete frames kept, the one assembling) and its DecodeThread
    std::uint64_t bytes_held = 0;   // their decoded images and the assembling frame's tiles
    std::uint64_t frames_lost = 0;  // begun and never complete there: cut off, short of tiles, refused (since it started)
};

struct ScreenImage {
    std::uint32_t rank = 0;
    std::string screen;  // CONFIG.md's name rule: [A-Za-z0-9_-]+, at most max_screen_name bytes
    std::vector<std::uint8_t> png;
};
constexpr std::size_t max_screen_name = 128;

// Sent only for a swap that showed motion (the tick's head, model or drawn wand differs from what the screens
// showed before), so a still scene costs the gateway no message a swap.
struct Swapped {
    std::uint32_t rank = 0;
    std::uint64_t tick = 0;
};

using ClusterMessage = std::variant<FrameViews, FrameTile, FrameMark, PoseTick, Stop, NodeStats, ScreenImage, Swapped>;

// The largest message a receiver accepts: a TILE at the link's own limit and its framing.
constexpr std::size_t max_cluster_message = std::size_t{default_max_payload} + 64;

std::vector<std::uint8_t> encode(const ClusterMessage& message);

// Over MPI a tile travels as one `tile` message whose pixels neither end copies: its head (every
// byte before the TILE's data) is written into the room before the data (TileBytes), and a node
// receives the message into a TileBytes of the data's size, the head landing in that room.
constexpr std::size_t tile_head_size = 1 + 8 + 4 + tile_fixed_size;
static_assert(tile_head_size <= tile_bytes_room, "a tile's head fits the room before its data");
struct TileHead {
    std::uint64_t frame = 0;
    TileFixedPart part;
};
// Validates the whole tile (HRR/1's rules) and throws std::invalid_argument where encode() would.
std::vector<std::uint8_t> encode_tile_head(std::uint64_t frame, const Tile& tile);
Result<TileHead> decode_tile_head(std::span<const std::uint8_t> bytes);
// The tile once its data has come, under every rule decode() applies to a `tile`.
Result<FrameTile> with_data(TileHead&& head, TileBytes&& data);
// The whole `tile` message of `tile` in frame `frame`, its head written into the room before the
// tile's data, where that room holds no head yet or this one: then the span (the head and the data)
// is valid while the tile lives. Null where the tile has no data (so no room) or its room holds
// another frame's head (a tile kept and sent again under a later number): encode() copies it then.
// The room is written once and only read after, so the tile may be shared (read) meanwhile; one
// thread at a time calls this for a tile. Throws where encode_tile_head() does.
std::optional<std::span<const std::uint8_t>> tile_message_in_place(std::uint64_t frame, const Tile& tile);
// The bytes a `tile` message of `message_size` bytes is received into, its data in place: a TileBytes
// of the data's size (nothing zeroed) and the span from the room's head position over the whole message.
// Null when the message is too short to be a tile with data.
struct TileReception {
    TileBytes data;
    std::span<std::uint8_t> message;
};
std::optional<TileReception> receive_in_place(std::size_t message_size);
// The message received there, decoded as decode() decodes it, a tile's data kept where it came.
Result<ClusterMessage> decode_in_place(TileReception&& received);
// The kind byte of an encoded message, when it names a kind.
std::optional<Kind> kind_of(std::span<const std::uint8_t> bytes);
// Exactly one message, every field validated (FRAME_BEGIN and TILE by HRR/1's own rules).
Result<ClusterMessage> decode(std::span<const std::uint8_t> bytes);

}  // namespace hrr::protocol::cluster
