// Gateway ↔ node messages: every kind round-trips, and a node refuses bytes
// that are short, long, of an unknown kind, or wrap an invalid HRR/1 message.
#include <gtest/gtest.h>

#include <algorithm>

#include "protocol/cluster_messages.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::protocol;
using namespace hrr::protocol::cluster;
using namespace hrr::test;

namespace {
std::vector<ClusterMessage> one_of_each() {
    PoseTick tick{42, 123456789, hrr::math::identity(), 0.065, tick_flag::link_up | tick_flag::wand_tracked};
    tick.head[12] = 0.5;
    tick.model[14] = -2.25;  // flown 2.25 m
    tick.clip_plane = {0, 0.6, 0.8, -1.5};
    tick.wand[13] = 1.25;
    return {FrameViews{7, frame_for(3, 2, simple_view(1, 64, 32), 1, 1)},
            FrameViews{9, frame_for(4, 3, simple_view(1, 64, 32), 1, 1), false, 6},
            FrameTile{7, raw_color_tile(3, 1, 0, 0, 16, 8)},
            FrameMark{7, 12},
            tick,
            Stop{},
            NodeStats{2, 59.9, 1000, 77, 3, 4.5, 0.01, 4, 123456789, 5},
            ScreenImage{3, "front-left", {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 1, 2, 3}},
            Swapped{4, 43}};
}
}  // namespace

TEST(ClusterMessages, EveryKindRoundTrips) {
    for (const ClusterMessage& m : one_of_each()) {
        const auto bytes = encode(m);
        auto back = decode(bytes);
        ASSERT_TRUE(back) << back.error().text;
        EXPECT_EQ(encode(back.value()), bytes) << "kind " << int(bytes[0]);
        EXPECT_EQ(back.value().index(), m.index());
    }
    const auto swapped = decode(encode(Swapped{4, 43}));
    EXPECT_EQ(std::get<Swapped>(swapped.value()).rank, 4u);
    EXPECT_EQ(std::get<Swapped>(swapped.value()).tick, 43u);
    const auto tile = decode(encode(FrameTile{7, raw_color_tile(3, 1, 0, 0, 16, 8)}));
    EXPECT_EQ(std::get<FrameTile>(tile.value()).tile.data.size(), 16u * 8 * 4);
}

TEST(ClusterMessages, ShortLongUnknownAndInvalidBytesAreRefused) {
    for (const ClusterMessage& m : one_of_each()) {
        auto bytes = encode(m);
        auto longer = bytes;
        longer.push_back(0);
        EXPECT_FALSE(decode(longer)) << "kind " << int(bytes[0]) << " with a byte too many";
        if (bytes.size() > 1) {
            bytes.pop_back();
            EXPECT_FALSE(decode(bytes)) << "kind " << int(bytes[0]) << " a byte short";
        }
    }
    EXPECT_FALSE(decode(std::vector<std::uint8_t>{}));
    EXPECT_FALSE(decode(std::vector<std::uint8_t>{99}));
    // A wrapped TILE whose own fields are invalid (w = 0) is refused by HRR/1's rules.
    auto bytes = encode(FrameTile{7, raw_color_tile(3, 1, 0, 0, 16, 8)});
    const std::size_t w_offset = 1 + 8 + 4 + 8 + 2 + 6 + 4;  // kind, frame, size; TILE: frame_id, view_id, 6 u8s, x, y
    bytes[w_offset] = bytes[w_offset + 1] = 0;
    const auto refused = decode(bytes);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::value_out_of_range);
    PoseTick bad;
    bad.head[0] = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(decode(encode(bad)));
    PoseTick flat;
    flat.model[5] = 0;  // it would make every view singular
    EXPECT_FALSE(decode(encode(flat)));
    // A frame keeps the pixels of an earlier frame, never of itself or a later one.
    for (std::uint64_t keeps : {9u, 10u}) {
        const auto later = decode(encode(FrameViews{9, frame_for(4, 3, simple_view(1, 64, 32), 1, 1), true, keeps}));
        ASSERT_FALSE(later) << keeps;
        EXPECT_EQ(later.error().code, ErrorCode::value_out_of_range);
    }
    const auto earlier = decode(encode(FrameViews{9, frame_for(4, 3, simple_view(1, 64, 32), 1, 1), true, 8}));
    ASSERT_TRUE(earlier);
    EXPECT_EQ(std::get<FrameViews>(earlier.value()).keeps_from, 8u);
}

TEST(ClusterMessages, ATileCutAtItsDataIsTheSameMessage) {
    const Tile tile = raw_color_tile(3, 1, 0, 0, 16, 8);
    const auto whole = encode(FrameTile{7, tile});
    const auto head = encode_tile_head(7, tile);
    ASSERT_EQ(head.size(), tile_head_size);
    EXPECT_TRUE(std::equal(head.begin(), head.end(), whole.begin())) << "the head is the message up to the TILE's data";
    EXPECT_EQ(whole.size(), tile_head_size + tile.data.size());
    EXPECT_EQ(kind_of(head), Kind::tile);

    auto decoded = decode_tile_head(head);
    ASSERT_TRUE(decoded) << decoded.error().text;
    EXPECT_EQ(decoded.value().frame, 7u);
    EXPECT_EQ(decoded.value().part.data_size, tile.data.size());
    EXPECT_TRUE(decoded.value().part.tile.data.empty());
    auto joined = with_data(std::move(decoded.value()), TileBytes(tile.data));
    ASSERT_TRUE(joined) << joined.error().text;
    EXPECT_EQ(joined.value().tile, tile);
}

TEST(ClusterMessages, ATileHeadAndDataThatDisagreeAreRefused) {
    const Tile tile = raw_color_tile(3, 1, 0, 0, 16, 8);
    const auto head = encode_tile_head(7, tile);
    auto fewer = decode_tile_head(head);
    ASSERT_TRUE(fewer);
    EXPECT_FALSE(with_data(std::move(fewer.value()), TileBytes(tile.data.size() - 1, 0))) << "data shorter than its head says";
    auto inconsistent = decode_tile_head(head);
    ASSERT_TRUE(inconsistent);
    inconsistent.value().part.tile.raw_size += 4;  // a raw tile's data must be exactly its raw size
    EXPECT_FALSE(with_data(std::move(inconsistent.value()), TileBytes(tile.data)));

    auto short_head = head;
    short_head.pop_back();
    EXPECT_FALSE(decode_tile_head(short_head));
    auto wrong_size = head;
    wrong_size[9] ^= 1;  // the u32 size no longer matches the fixed part's data_size
    EXPECT_FALSE(decode_tile_head(wrong_size));
    auto not_a_tile = head;
    not_a_tile[0] = std::uint8_t(Kind::frame_mark);
    EXPECT_FALSE(decode_tile_head(not_a_tile));
    auto bad_codec = head;
    bad_codec[1 + 8 + 4 + 8 + 2 + 1] = 200;  // TILE codec
    EXPECT_FALSE(decode_tile_head(bad_codec));
    EXPECT_FALSE(kind_of(std::vector<std::uint8_t>{}));
    EXPECT_FALSE(kind_of(std::vector<std::uint8_t>{99}));
}

TEST(ClusterMessages, ATileIsSentFromItsOwnBytesWithItsHeadInTheRoomBeforeThem) {
    Tile tile = raw_color_tile(3, 1, 0, 0, 16, 8);
    const std::uint8_t* const pixels = tile.data.data();
    const auto in_place = tile_message_in_place(7, tile);
    ASSERT_TRUE(in_place);
    const auto whole = encode(FrameTile{7, tile});
    EXPECT_TRUE(std::ranges::equal(*in_place, whole)) << "the same bytes as the encoded message";
    EXPECT_EQ(in_place->data() + tile_head_size, pixels) << "its data where the tile holds it, not a copy";
    EXPECT_EQ(tile_message_in_place(7, tile)->data(), in_place->data()) << "the same head again: the same bytes";
    EXPECT_FALSE(tile_message_in_place(8, tile)) << "the room holds frame 7's head; frame 8's must be a copy";
    EXPECT_TRUE(std::ranges::equal(*in_place, whole)) << "and frame 7's message is left as it was";
    const Tile copy = tile;  // a copy has a room of its own, not yet written
    EXPECT_TRUE(tile_message_in_place(8, copy));
    Tile flagged = raw_color_tile(3, 1, 0, 0, 16, 8);
    flagged.tile_flags = tile_flag::background;
    flagged.data.clear();
    flagged.data.shrink_to_fit();
    flagged.raw_size = 0;
    EXPECT_FALSE(tile_message_in_place(7, flagged)) << "no data, no room: encoded apart";
    Tile invalid = raw_color_tile(3, 1, 0, 0, 16, 8);
    invalid.raw_size += 1;
    EXPECT_THROW(tile_message_in_place(7, invalid), std::invalid_argument);
}

TEST(ClusterMessages, AMessageReceivedInPlaceDecodesAsDecodeDoesKeepingATilesDataWhereItCame) {
    const Tile tile = raw_color_tile(3, 1, 0, 0, 16, 8);
    const auto bytes = encode(FrameTile{7, tile});
    auto received = receive_in_place(bytes.size());
    ASSERT_TRUE(received);
    EXPECT_EQ(received->data.size(), tile.data.size());
    ASSERT_EQ(received->message.size(), bytes.size());
    std::ranges::copy(bytes, received->message.begin());
    const std::uint8_t* const where = received->data.data();
    auto decoded = decode_in_place(std::move(*received));
    ASSERT_TRUE(decoded) << decoded.error().text;
    const auto& got = std::get<FrameTile>(decoded.value());
    EXPECT_EQ(got.frame, 7u);
    EXPECT_EQ(got.tile, tile);
    EXPECT_EQ(got.tile.data.data(), where) << "the data stays where MPI put it";

    // Any other message as long decodes from there as decode() decodes it; one no longer than a tile's head is not taken.
    const auto views = encode(FrameViews{9, frame_for(4, 3, simple_view(1, 64, 32), 1, 1), true, 0});
    auto as_views = receive_in_place(views.size());
    ASSERT_TRUE(as_views);
    std::ranges::copy(views, as_views->message.begin());
    auto decoded_views = decode_in_place(std::move(*as_views));
    ASSERT_TRUE(decoded_views) << decoded_views.error().text;
    EXPECT_EQ(encode(decoded_views.value()), views);
    EXPECT_FALSE(receive_in_place(tile_head_size));
    EXPECT_FALSE(receive_in_place(0));

    // What decode() refuses, decode_in_place() refuses: a head whose size disagrees with the bytes that came.
    auto longer = receive_in_place(bytes.size() + 1);
    std::ranges::copy(bytes, longer->message.begin());
    EXPECT_FALSE(decode_in_place(std::move(*longer)));
    auto bad = bytes;
    bad[1 + 8 + 4 + 8 + 2 + 1] = 200;  // TILE codec
    auto bad_codec = receive_in_place(bad.size());
    std::ranges::copy(bad, bad_codec->message.begin());
    EXPECT_FALSE(decode_in_place(std::move(*bad_codec)));
}

TEST(TileBytes, KeepsAZeroedRoomBeforeItsBytesThroughGrowthAndCopies) {
    TileBytes bytes;
    EXPECT_TRUE(bytes.room().empty()) << "nothing allocated, no room";
    bytes.assign({1, 2, 3});
    ASSERT_EQ(bytes.room().size(), tile_bytes_room);
    EXPECT_TRUE(std::ranges::all_of(bytes.room(), [](std::uint8_t b) { return b == 0; }));
    bytes.room()[0] = 9;
    bytes.resize(100000, 0);  // moves to new storage: a new room, zeroed
    EXPECT_EQ(bytes.room()[0], 0);
    EXPECT_EQ(bytes[2], 3);
    EXPECT_EQ(bytes[99999], 0);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(bytes.data()) % 16, 0u) << "operator new's alignment kept";
    TileBytes copy = bytes;
    EXPECT_EQ(copy, bytes);
    EXPECT_NE(copy.room().data(), bytes.room().data());
}

TEST(ClusterMessages, AScreenImageIsANamedPngOrRefused) {
    const ScreenImage good{1, "floor_2", {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0}};
    EXPECT_THROW(encode(ScreenImage{1, "no spaces", good.png}), std::invalid_argument);
    EXPECT_THROW(encode(ScreenImage{1, "", good.png}), std::invalid_argument);
    auto bytes = encode(good);
    auto renamed = bytes;
    renamed[1 + 4 + 2] = ' ';  // the name's first byte
    EXPECT_FALSE(decode(renamed)) << "a name outside [A-Za-z0-9_-]";
    auto not_png = bytes;
    not_png[1 + 4 + 2 + good.screen.size() + 4 + 1] = 'J';
    EXPECT_FALSE(decode(not_png)) << "not a PNG's signature";
    const auto back = decode(bytes);
    ASSERT_TRUE(back);
    EXPECT_EQ(std::get<ScreenImage>(back.value()).screen, "floor_2");
    EXPECT_EQ(std::get<ScreenImage>(back.value()).png, good.png);
}

TEST(ClusterMessages, ATicksMenuRoundTripsAndAMenuOutOfItsBoundsIsRefused) {
    PoseTick tick;
    tick.tick = 3;
    MenuShown menu;
    menu.panel_to_room[12] = 0.5;
    menu.title = "Timestep 1 of 4";
    menu.entries = {{"Play", false, false}, {"Show wheels", true, true}};
    menu.highlighted = 1;
    menu.cursor = std::array<double, 2>{0.01, -0.02};
    tick.menu = menu;
    const auto bytes = encode(tick);
    const auto back = decode(bytes);
    ASSERT_TRUE(back) << back.error().text;
    EXPECT_EQ(std::get<PoseTick>(back.value()).menu, menu);
    EXPECT_FALSE(std::get<PoseTick>(decode(encode(PoseTick{})).value()).menu);
    // The highlighted entry's byte: after the tick's fixed part, the menu flag and its panel.
    auto wrong = bytes;
    const std::size_t highlighted_at = 1 + 8 + 8 + 128 + 8 + 1 + 128 + 128 + 32 + 1 + 128;
    ASSERT_EQ(wrong[highlighted_at], 1);
    wrong[highlighted_at] = 2;
    EXPECT_FALSE(decode(wrong)) << "a highlight past the entries";
    wrong[highlighted_at] = 255;
    EXPECT_TRUE(decode(wrong)) << "255: none";
    auto bad = tick;
    bad.menu->entries[0].label = "tab\there";
    EXPECT_THROW(encode(bad), std::invalid_argument);
    bad.menu->entries.assign(33, {"x", false, false});
    bad.menu->highlighted.reset();
    EXPECT_THROW(encode(bad), std::invalid_argument);
    EXPECT_EQ(menu_text("caf\xc3\xa9"), "caf??");
    EXPECT_EQ(menu_text(std::string(100, 'a')).size(), max_menu_label);
}
