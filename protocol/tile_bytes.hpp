#pragma once
// A tile's encoded bytes (protocol::Tile::data): a byte array like a
// std::vector<std::uint8_t>, with two differences that the cluster's fan-out
// needs (bench/RESULTS.md: each cost it several per cent of its throughput):
// - `tile_bytes_room` bytes of room before the first byte, zeroed when
//   allocated and not part of the value (not compared, not copied). Over MPI a
//   tile travels as one message, its cluster head directly before its data
//   (protocol/cluster_messages.hpp): the gateway writes the head into the room
//   of the tile the link decoded, and a node receives head and data into a
//   tile of its own, so that neither end copies the pixels;
// - resize(n) leaves the bytes it adds unset, as a buffer that MPI or a codec
//   is about to fill should be; resize(n, value) sets them.
// Copies and range assignments of contiguous bytes are one memcpy (a
// std::vector with an allocator of its own would copy byte by byte).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <new>
#include <span>
#include <utility>

namespace hrr::protocol {

constexpr std::size_t tile_bytes_room = 64;  // a multiple of 16: the bytes keep operator new's alignment

class TileBytes {
public:
    using value_type = std::uint8_t;
    using size_type = std::size_t;
    using difference_type = std::ptrdiff_t;
    using reference = std::uint8_t&;
    using const_reference = const std::uint8_t&;
    using pointer = std::uint8_t*;
    using const_pointer = const std::uint8_t*;
    using iterator = std::uint8_t*;
    using const_iterator = const std::uint8_t*;

    TileBytes() = default;
    explicit TileBytes(size_type n) { resize(n); }  // unset
    TileBytes(size_type n, std::uint8_t value) { resize(n, value); }
    template <std::input_iterator It>
    TileBytes(It first, It last) {
        assign(first, last);
    }
    TileBytes(std::initializer_list<std::uint8_t> bytes) { assign(bytes.begin(), bytes.end()); }
    TileBytes(const TileBytes& other) { assign(other.begin(), other.end()); }
    TileBytes(TileBytes&& other) noexcept
        : block_(std::exchange(other.block_, nullptr)), size_(std::exchange(other.size_, 0)), capacity_(std::exchange(other.capacity_, 0)) {}
    TileBytes& operator=(const TileBytes& other) {
        if (this != &other) assign(other.begin(), other.end());
        return *this;
    }
    TileBytes& operator=(TileBytes&& other) noexcept {
        TileBytes gone(std::move(*this));
        block_ = std::exchange(other.block_, nullptr);
        size_ = std::exchange(other.size_, 0);
        capacity_ = std::exchange(other.capacity_, 0);
        return *this;
    }
    ~TileBytes() { ::operator delete(block_); }

    std::uint8_t* data() noexcept { return block_ ? block_ + tile_bytes_room : nullptr; }
    const std::uint8_t* data() const noexcept { return block_ ? block_ + tile_bytes_room : nullptr; }
    size_type size() const noexcept { return size_; }
    size_type capacity() const noexcept { return capacity_; }
    bool empty() const noexcept { return size_ == 0; }
    iterator begin() noexcept { return data(); }
    iterator end() noexcept { return data() + size_; }
    const_iterator begin() const noexcept { return data(); }
    const_iterator end() const noexcept { return data() + size_; }
    std::uint8_t& operator[](size_type i) noexcept { return data()[i]; }
    const std::uint8_t& operator[](size_type i) const noexcept { return data()[i]; }

    // The room before the bytes; empty while nothing is allocated. It is not part of the value, so a
    // const TileBytes lends it too: whoever writes it makes sure that no one reads it meanwhile.
    std::span<std::uint8_t> room() const noexcept { return block_ ? std::span<std::uint8_t>(block_, tile_bytes_room) : std::span<std::uint8_t>(); }

    void reserve(size_type n) {
        if (n > capacity_) reallocate(n, size_);
    }
    void resize(size_type n) {
        reserve(n);
        size_ = n;
    }
    void resize(size_type n, std::uint8_t value) {
        const size_type old = size_;
        resize(n);
        if (n > old) std::memset(data() + old, value, n - old);
    }
    void clear() noexcept { size_ = 0; }
    void shrink_to_fit() {
        if (size_ == 0) *this = TileBytes();
        else if (size_ < capacity_) reallocate(size_, size_);
    }
    void push_back(std::uint8_t byte) {
        if (size_ == capacity_) reallocate(std::max<size_type>(2 * capacity_, 64), size_);
        data()[size_++] = byte;
    }
    template <std::input_iterator It>
    void assign(It first, It last) {
        if constexpr (std::contiguous_iterator<It>) {
            const auto n = static_cast<size_type>(last - first);
            if (n > capacity_) reallocate(n, 0);
            if (n > 0) std::memmove(data(), std::to_address(first), n);
            size_ = n;
        } else {
            clear();
            for (; first != last; ++first) push_back(static_cast<std::uint8_t>(*first));
        }
    }
    void assign(std::initializer_list<std::uint8_t> bytes) { assign(bytes.begin(), bytes.end()); }
    void assign(size_type n, std::uint8_t value) {
        clear();
        resize(n, value);
    }
    friend bool operator==(const TileBytes& a, const TileBytes& b) noexcept {
        return a.size_ == b.size_ && (a.size_ == 0 || std::memcmp(a.data(), b.data(), a.size_) == 0);
    }

private:
    // New storage of `n` bytes, the first `keep` kept; its room zeroed.
    void reallocate(size_type n, size_type keep) {
        auto* block = static_cast<std::uint8_t*>(::operator new(tile_bytes_room + n));
        std::memset(block, 0, tile_bytes_room);
        if (keep > 0) std::memcpy(block + tile_bytes_room, data(), keep);
        ::operator delete(block_);
        block_ = block;
        capacity_ = n;
    }

    std::uint8_t* block_ = nullptr;  // the room, then capacity_ bytes
    size_type size_ = 0;
    size_type capacity_ = 0;
};

}  // namespace hrr::protocol
