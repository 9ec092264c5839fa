#pragma once
// Explicit little-endian field encoding. Every field is written and read one
// by one, never by copying a struct, so the wire format is independent of the
// host's endianness, padding and alignment.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hrr::protocol {

// Appends fields to a byte vector that it does not own.
class WireWriter {
public:
    explicit WireWriter(std::vector<std::uint8_t>& out) : out_(out) {}

    void u8(std::uint8_t v) { out_.push_back(v); }
    void u16(std::uint16_t v) { put_le(v, 2); }
    void u32(std::uint32_t v) { put_le(v, 4); }
    void u64(std::uint64_t v) { put_le(v, 8); }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void bytes(std::span<const std::uint8_t> data) { out_.insert(out_.end(), data.begin(), data.end()); }
    // u16 length + UTF-8 bytes; the caller has validated the length.
    void string(std::string_view s) {
        u16(static_cast<std::uint16_t>(s.size()));
        out_.insert(out_.end(), s.begin(), s.end());
    }

private:
    void put_le(std::uint64_t v, int size) {
        for (int i = 0; i < size; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    std::vector<std::uint8_t>& out_;
};

// Reads fields from a byte span. A read past the end sets a sticky failure
// flag and yields zero, so a decoder reads all fields, then checks ok() once.
class WireReader {
public:
    explicit WireReader(std::span<const std::uint8_t> in) : in_(in) {}

    std::uint8_t u8() { return static_cast<std::uint8_t>(get_le(1)); }
    std::uint16_t u16() { return static_cast<std::uint16_t>(get_le(2)); }
    std::uint32_t u32() { return static_cast<std::uint32_t>(get_le(4)); }
    std::uint64_t u64() { return get_le(8); }
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    float f32() { return std::bit_cast<float>(u32()); }
    double f64() { return std::bit_cast<double>(u64()); }
    std::span<const std::uint8_t> bytes(std::size_t n) {
        if (!take(n)) return {};
        return in_.subspan(position_ - n, n);
    }
    std::string string() {
        const std::uint16_t n = u16();
        const auto raw = bytes(n);
        return std::string(raw.begin(), raw.end());
    }

    bool ok() const { return ok_; }
    std::size_t remaining() const { return in_.size() - position_; }
    std::size_t position() const { return position_; }

private:
    bool take(std::size_t n) {
        if (!ok_ || in_.size() - position_ < n) {
            ok_ = false;
            return false;
        }
        position_ += n;
        return true;
    }
    std::uint64_t get_le(int size) {
        if (!take(static_cast<std::size_t>(size))) return 0;
        std::uint64_t v = 0;
        for (int i = 0; i < size; ++i)
            v |= static_cast<std::uint64_t>(in_[position_ - static_cast<std::size_t>(size) + static_cast<std::size_t>(i)]) << (8 * i);
        return v;
    }

    std::span<const std::uint8_t> in_;
    std::size_t position_ = 0;
    bool ok_ = true;
};

}  // namespace hrr::protocol
