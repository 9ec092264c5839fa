#include "protocol/codec/entropy.hpp"

#include <lz4.h>
#include <zstd.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace hrr::protocol::codec {

namespace {
struct ZstdContexts {
    std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> compress{ZSTD_createCCtx(), ZSTD_freeCCtx};
    std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> decompress{ZSTD_createDCtx(), ZSTD_freeDCtx};
};
ZstdContexts& zstd_contexts() {
    thread_local ZstdContexts contexts;
    return contexts;
}
}  // namespace

std::size_t entropy_encode(Entropy entropy, std::span<const std::uint8_t> in, const EntropyLevel& level, ScratchBuffer& out) {
    switch (entropy) {
        case Entropy::none: break;
        case Entropy::lz4: {
            if (in.size() > LZ4_MAX_INPUT_SIZE) throw std::length_error("tile too large for LZ4");
            const int bound = LZ4_compressBound(static_cast<int>(in.size()));
            auto dst = out.reserve(static_cast<std::size_t>(bound));
            const int n = LZ4_compress_fast(reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(dst.data()),
                                            static_cast<int>(in.size()), bound, std::max(1, level.lz4_acceleration));
            if (n <= 0) throw std::runtime_error("LZ4 compression failed");
            return static_cast<std::size_t>(n);
        }
        case Entropy::zstd: {
            auto dst = out.reserve(ZSTD_compressBound(in.size()));
            const std::size_t n = ZSTD_compressCCtx(zstd_contexts().compress.get(), dst.data(), dst.size(), in.data(), in.size(),
                                                    level.zstd_level);
            if (ZSTD_isError(n)) throw std::runtime_error(std::string("Zstandard compression failed: ") + ZSTD_getErrorName(n));
            return n;
        }
    }
    throw std::invalid_argument("entropy_encode needs LZ4 or Zstd");
}

bool entropy_decode(Entropy entropy, std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
    switch (entropy) {
        case Entropy::none:
            if (in.size() != out.size()) return false;
            std::copy(in.begin(), in.end(), out.begin());
            return true;
        case Entropy::lz4: {
            if (in.size() > LZ4_MAX_INPUT_SIZE || out.size() > LZ4_MAX_INPUT_SIZE) return false;
            const int n = LZ4_decompress_safe(reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(out.data()),
                                              static_cast<int>(in.size()), static_cast<int>(out.size()));
            return n >= 0 && static_cast<std::size_t>(n) == out.size();
        }
        case Entropy::zstd: {
            const std::size_t n = ZSTD_decompressDCtx(zstd_contexts().decompress.get(), out.data(), out.size(), in.data(), in.size());
            return !ZSTD_isError(n) && n == out.size();
        }
    }
    return false;
}

}  // namespace hrr::protocol::codec
