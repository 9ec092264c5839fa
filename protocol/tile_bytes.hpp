#pragma once
// A tile's encoded bytes (protocol::Tile::data): a std::vector whose
// allocator keeps `tile_bytes_room` bytes of room before the first byte, and
// leaves the bytes that a resize adds unset instead of zeroing them.
//
// Why: over MPI a tile travels as one message, its cluster head directly
// before its data (protocol/cluster_messages.hpp). With the room, the gateway
// writes the head in front of the bytes the link decoded, and a node receives
// head and data into a tile of its own, so that neither end copies the pixels
// nor zeroes a buffer that MPI is about to fill (each costs several per cent
// of the fan-out's throughput: bench/RESULTS.md).
//
// The rule that comes with it: whatever grows a TileBytes writes every byte it
// grows (assign, insert and push_back do; resize(n) does not, resize(n, 0) does).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <span>
#include <utility>
#include <vector>

namespace hrr::protocol {

constexpr std::size_t tile_bytes_room = 64;  // a multiple of 16: the bytes keep operator new's alignment

template <class T>
struct TileByteAllocator {
    static_assert(sizeof(T) == 1, "room is counted in bytes");
    using value_type = T;
    TileByteAllocator() = default;
    template <class U>
    TileByteAllocator(const TileByteAllocator<U>&) noexcept {}

    T* allocate(std::size_t n) {
        auto* block = static_cast<unsigned char*>(::operator new(n + tile_bytes_room));
        std::memset(block, 0, tile_bytes_room);  // a room not yet written holds no cluster head (cluster_messages.hpp)
        return reinterpret_cast<T*>(block + tile_bytes_room);
    }
    void deallocate(T* p, std::size_t) noexcept { ::operator delete(reinterpret_cast<unsigned char*>(p) - tile_bytes_room); }

    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;  // default-initialised: left unset
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const TileByteAllocator<U>&) const noexcept {
        return true;
    }
};

using TileBytes = std::vector<std::uint8_t, TileByteAllocator<std::uint8_t>>;

// The room before the bytes; empty where nothing is allocated (an empty TileBytes).
inline std::span<std::uint8_t> room_before(TileBytes& bytes) {
    if (bytes.capacity() == 0) return {};
    return {bytes.data() - tile_bytes_room, tile_bytes_room};
}

}  // namespace hrr::protocol
