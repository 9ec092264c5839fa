#pragma once
// The lossless stage after any codec (PROTOCOL.md §3 TILE entropy): LZ4 block
// or Zstandard frame. Compression contexts are kept per thread.

#include <cstdint>
#include <span>
#include <vector>

#include "common/image/scratch_buffer.hpp"
#include "protocol/messages.hpp"

namespace hrr::protocol::codec {

struct EntropyLevel {
    int lz4_acceleration = 1;  // LZ4_compress_fast: 1 is LZ4's default, larger is faster
    int zstd_level = 1;        // ZSTD_compressCCtx level; negative levels are faster still
};

// Compresses `in` (LZ4 or Zstd) into `out`; returns the compressed size.
std::size_t entropy_encode(Entropy entropy, std::span<const std::uint8_t> in, const EntropyLevel& level, ScratchBuffer& out);

// Decompresses exactly out.size() bytes; false if the input is corrupt or of another size.
bool entropy_decode(Entropy entropy, std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

}  // namespace hrr::protocol::codec
