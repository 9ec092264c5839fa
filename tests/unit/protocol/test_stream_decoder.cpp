// The stream decoder fed in chunks of every size, and its memory discipline.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "protocol/stream_decoder.hpp"
#include "tests/support/protocol_samples.hpp"

// GCC cannot see that every operator new of this binary is the malloc below.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Records the largest single allocation of this test binary, so a test can
// assert that an announced payload was never allocated.
namespace {
std::atomic<std::size_t> largest_allocation{0};
}
void* operator new(std::size_t size) {
    std::size_t seen = largest_allocation.load();
    while (size > seen && !largest_allocation.compare_exchange_weak(seen, size)) {
    }
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace hrr::protocol;
using namespace hrr::test;

namespace {

std::vector<std::uint8_t> conversation_bytes(std::vector<Message>& messages) {
    std::vector<std::uint8_t> all;
    std::uint32_t seq = 0;
    for (const auto& c : golden_cases()) {
        messages.push_back(c.message);
        auto b = encode(c.message, seq++);
        all.insert(all.end(), b.begin(), b.end());
    }
    return all;
}

std::vector<Message> decode_in_chunks(const std::vector<std::uint8_t>& bytes, const std::vector<std::size_t>& cuts) {
    StreamDecoder decoder;
    std::vector<Message> out;
    std::size_t begin = 0;
    for (std::size_t i = 0; i <= cuts.size(); ++i) {
        const std::size_t end = i < cuts.size() ? cuts[i] : bytes.size();
        std::span<const std::uint8_t> chunk(bytes.data() + begin, end - begin);
        while (true) {
            auto step = decoder.decode(chunk);
            if (auto* m = std::get_if<Message>(&step)) {
                out.push_back(std::move(*m));
                continue;
            }
            if (auto* e = std::get_if<ProtocolError>(&step)) ADD_FAILURE() << e->text;
            if (chunk.empty()) break;
        }
        begin = end;
    }
    return out;
}

}  // namespace

TEST(StreamDecoder, WholeBufferAtOnce) {
    std::vector<Message> expected;
    const auto bytes = conversation_bytes(expected);
    EXPECT_EQ(decode_in_chunks(bytes, {}), expected);
}

TEST(StreamDecoder, OneByteAtATime) {
    std::vector<Message> expected;
    const auto bytes = conversation_bytes(expected);
    std::vector<std::size_t> cuts;
    for (std::size_t i = 1; i < bytes.size(); ++i) cuts.push_back(i);
    EXPECT_EQ(decode_in_chunks(bytes, cuts), expected);
}

TEST(StreamDecoder, RandomChunkSizes) {
    std::vector<Message> expected;
    const auto bytes = conversation_bytes(expected);
    std::mt19937 rng(1234);
    for (int round = 0; round < 50; ++round) {
        std::vector<std::size_t> cuts;
        std::size_t at = 0;
        while (true) {
            at += 1 + rng() % 97;
            if (at >= bytes.size()) break;
            cuts.push_back(at);
        }
        EXPECT_EQ(decode_in_chunks(bytes, cuts), expected) << "round " << round;
    }
}

TEST(StreamDecoder, CountsMessagesAndBytes) {
    std::vector<Message> expected;
    const auto bytes = conversation_bytes(expected);
    StreamDecoder decoder;
    std::span<const std::uint8_t> input(bytes);
    while (!input.empty()) decoder.decode(input);
    EXPECT_EQ(decoder.messages_decoded(), expected.size());
    EXPECT_EQ(decoder.bytes_consumed(), bytes.size());
}

TEST(StreamDecoder, FourGibAnnouncementIsRefusedWithoutAllocating) {
    auto bytes = encode(Ping{}, 0);
    bytes.resize(header_size);
    bytes[8] = bytes[9] = bytes[10] = bytes[11] = 0xff;  // 4 GiB - 1
    StreamDecoder decoder;
    largest_allocation = 0;
    std::span<const std::uint8_t> input(bytes);
    auto step = decoder.decode(input);
    ASSERT_TRUE(std::holds_alternative<ProtocolError>(step));
    EXPECT_EQ(std::get<ProtocolError>(step).code, ErrorCode::payload_too_large);
    EXPECT_LT(largest_allocation.load(), std::size_t{1} << 20);
}

TEST(StreamDecoder, PayloadJustUnderTheLimitIsAllocatedOnlyWhenAnnounced) {
    // 64 MiB announced and accepted: storage follows the announcement, which the limit bounds.
    auto bytes = encode(Ping{}, 0);
    bytes.resize(header_size);
    const std::uint32_t size = default_max_payload;
    for (int i = 0; i < 4; ++i) bytes[8 + i] = static_cast<std::uint8_t>(size >> (8 * i));
    bytes[5] = 0x7e;  // unknown type: skipped, so not stored at all
    StreamDecoder decoder;
    largest_allocation = 0;
    std::span<const std::uint8_t> input(bytes);
    auto step = decoder.decode(input);
    EXPECT_TRUE(std::holds_alternative<NeedMoreBytes>(step));
    EXPECT_LT(largest_allocation.load(), std::size_t{1} << 20);
}

TEST(StreamDecoder, AnnouncedPayloadIsStoredOnlyAsItsBytesArrive) {
    // After HELLO, a TILE announcing 64 MiB of which 4 KiB arrive: storage follows the bytes, not the header.
    auto bytes = encode(Hello{Role::server, 1, 1, all_codecs_mask, default_max_payload, "s"}, 0);
    auto tile = encode(Ping{}, 1);
    tile.resize(header_size);
    const std::uint32_t size = default_max_payload;
    for (int i = 0; i < 4; ++i) tile[8 + i] = static_cast<std::uint8_t>(size >> (8 * i));
    tile[5] = static_cast<std::uint8_t>(MessageType::tile);
    tile.resize(header_size + 4096, 0x5a);
    StreamDecoder decoder;
    std::span<const std::uint8_t> hello(bytes);
    ASSERT_TRUE(std::holds_alternative<Message>(decoder.decode(hello)));
    largest_allocation = 0;
    std::span<const std::uint8_t> input(tile);
    auto step = decoder.decode(input);
    EXPECT_TRUE(std::holds_alternative<NeedMoreBytes>(step));
    EXPECT_TRUE(input.empty());
    EXPECT_LT(largest_allocation.load(), std::size_t{64} << 10);
}

TEST(StreamDecoder, AFirstMessageLargerThanAnyHelloIs4) {
    // A peer that has not said HELLO cannot make us store more than a HELLO.
    auto bytes = encode(Ping{}, 0);
    bytes.resize(header_size);
    const std::uint32_t size = largest_opening_payload + 1;
    for (int i = 0; i < 4; ++i) bytes[8 + i] = static_cast<std::uint8_t>(size >> (8 * i));
    bytes[5] = static_cast<std::uint8_t>(MessageType::hello);
    StreamDecoder decoder(default_max_payload, largest_opening_payload);
    std::span<const std::uint8_t> input(bytes);
    auto step = decoder.decode(input);
    ASSERT_TRUE(std::holds_alternative<ProtocolError>(step));
    EXPECT_EQ(std::get<ProtocolError>(step).code, ErrorCode::payload_too_large);
}
