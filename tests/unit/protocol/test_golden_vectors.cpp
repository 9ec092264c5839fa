// Each message type against a hand-checked byte vector (tests/data/golden/):
// our encoder must produce exactly those bytes, our decoder must read them back.
#include <gtest/gtest.h>

#include "protocol/message_codec.hpp"
#include "protocol/stream_decoder.hpp"
#include "tests/support/protocol_samples.hpp"

using namespace hrr::protocol;
using namespace hrr::test;

class GoldenVector : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(GoldenVector, EncodesToExactBytes) {
    const auto& c = GetParam();
    const auto expected = read_hex_file(test_data_dir() / "golden" / (c.file + ".hex"));
    ASSERT_GE(expected.size(), header_size);
    EXPECT_EQ(encode(c.message, c.sequence), expected);
}

TEST_P(GoldenVector, DecodesBackToTheMessage) {
    const auto& c = GetParam();
    const auto bytes = read_hex_file(test_data_dir() / "golden" / (c.file + ".hex"));
    auto header = parse_header(std::span<const std::uint8_t, header_size>(bytes.data(), header_size));
    ASSERT_TRUE(header.ok());
    EXPECT_EQ(header.value().sequence, c.sequence);
    EXPECT_EQ(header.value().payload_size, bytes.size() - header_size);
    auto decoded = decode_payload(static_cast<MessageType>(header.value().type),
                                  std::span<const std::uint8_t>(bytes).subspan(header_size));
    ASSERT_TRUE(decoded.ok()) << decoded.error().text;
    EXPECT_EQ(decoded.value(), c.message);
}

INSTANTIATE_TEST_SUITE_P(AllMessageTypes, GoldenVector, ::testing::ValuesIn(golden_cases()),
                         [](const auto& info) { return info.param.file; });

TEST(GoldenVectors, CoverEveryMessageType) {
    std::set<MessageType> covered;
    for (const auto& c : golden_cases()) covered.insert(type_of(c.message));
    EXPECT_EQ(covered.size(), std::variant_size_v<Message>);
}
