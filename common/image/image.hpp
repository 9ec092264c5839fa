#pragma once
// A non-owning 2-D view of pixels with a row stride, the one currency of every
// pixel kernel (codecs, reprojection, compositing): a tile is a sub-view of
// its frame's buffer, so nothing is copied to cut a frame into tiles.

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace hrr {

// Four bytes in memory order R, G, B, A, as HRR/1 RGBA8 has them on the wire.
struct Rgba8 {
    std::uint8_t r = 0, g = 0, b = 0, a = 0;
    bool operator==(const Rgba8&) const = default;
};
static_assert(sizeof(Rgba8) == 4 && std::is_trivially_copyable_v<Rgba8>);

template <class T>
struct ImageView {
    T* data = nullptr;
    int width = 0;
    int height = 0;
    std::ptrdiff_t stride = 0;  // elements from one row to the next

    T* row(int y) const { return data + y * stride; }
    T& at(int x, int y) const { return data[y * stride + x]; }
    ImageView sub(int x, int y, int w, int h) const { return {data + y * stride + x, w, h, stride}; }
    bool contiguous() const { return stride == width; }
    // w·h, or 0 for an empty (or negatively sized) view.
    std::size_t pixel_count() const { return width > 0 && height > 0 ? std::size_t(width) * std::size_t(height) : 0; }
    operator ImageView<const T>() const
        requires(!std::is_const_v<T>)
    {
        return {data, width, height, stride};
    }
};

// Owns its pixels; hands out views.
template <class T>
class Image {
public:
    Image() = default;
    Image(int width, int height, T fill = T{}) : width_(width), height_(height), pixels_(std::size_t(width) * height, fill) {}
    ImageView<T> view() { return {pixels_.data(), width_, height_, width_}; }
    ImageView<const T> view() const { return {pixels_.data(), width_, height_, width_}; }
    int width() const { return width_; }
    int height() const { return height_; }
    T* data() { return pixels_.data(); }
    const T* data() const { return pixels_.data(); }
    T& at(int x, int y) { return pixels_[std::size_t(y) * width_ + x]; }
    const T& at(int x, int y) const { return pixels_[std::size_t(y) * width_ + x]; }
    std::size_t size() const { return pixels_.size(); }

private:
    int width_ = 0;
    int height_ = 0;
    std::vector<T> pixels_;
};

}  // namespace hrr
