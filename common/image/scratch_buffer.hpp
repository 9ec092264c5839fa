#pragma once
// A grow-only byte buffer that is never zero-filled: codecs write a tile's
// bytes into it and the result is copied out once, at its final size. One per
// thread, so the hot path neither allocates nor clears.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

namespace hrr {

class ScratchBuffer {
public:
    // At least `size` writable bytes; contents are unspecified.
    std::span<std::uint8_t> reserve(std::size_t size) {
        if (size > capacity_) {
            data_ = std::make_unique_for_overwrite<std::uint8_t[]>(size);
            capacity_ = size;
        }
        return {data_.get(), size};
    }
    std::uint8_t* data() { return data_.get(); }

private:
    std::unique_ptr<std::uint8_t[]> data_;
    std::size_t capacity_ = 0;
};

}  // namespace hrr
