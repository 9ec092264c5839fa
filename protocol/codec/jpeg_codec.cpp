#include "protocol/codec/jpeg_codec.hpp"

#include <turbojpeg.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace hrr::protocol::codec {

namespace {
struct Handles {
    tjhandle compress = tjInitCompress();
    tjhandle decompress = tjInitDecompress();
    ~Handles() {
        if (compress) tjDestroy(compress);
        if (decompress) tjDestroy(decompress);
    }
};
Handles& handles() {
    thread_local Handles h;
    return h;
}
int tj_subsampling(JpegSubsampling s) {
    switch (s) {
        case JpegSubsampling::s444: return TJSAMP_444;
        case JpegSubsampling::s422: return TJSAMP_422;
        case JpegSubsampling::s420: return TJSAMP_420;
    }
    return TJSAMP_444;
}
}  // namespace

std::size_t jpeg_max_size(int width, int height, JpegSubsampling subsampling) {
    return tjBufSize(width, height, tj_subsampling(subsampling));
}

std::size_t jpeg_encode(ImageView<const Rgba8> rgba, int quality, JpegSubsampling subsampling, ScratchBuffer& out) {
    tjhandle h = handles().compress;
    if (!h) throw std::runtime_error("TurboJPEG: cannot create a compressor");
    const int samp = tj_subsampling(subsampling);
    const unsigned long bound = tjBufSize(rgba.width, rgba.height, samp);
    unsigned char* dst = out.reserve(bound).data();
    unsigned long size = bound;
    if (tjCompress2(h, reinterpret_cast<const unsigned char*>(rgba.data), rgba.width, int(rgba.stride * 4), rgba.height, TJPF_RGBX,
                    &dst, &size, samp, quality, TJFLAG_NOREALLOC) != 0)
        throw std::runtime_error(std::string("TurboJPEG: ") + tjGetErrorStr2(h));
    return size;
}

namespace {
// One JPEG, from its SOI marker to its EOI marker: libjpeg stops at EOI and would
// silently ignore whatever follows, which is not this tile.
bool is_one_jpeg(std::span<const std::uint8_t> jpeg) {
    return jpeg.size() >= 4 && jpeg[0] == 0xFF && jpeg[1] == 0xD8 && jpeg[jpeg.size() - 2] == 0xFF && jpeg.back() == 0xD9;
}
}  // namespace

bool jpeg_decode(std::span<const std::uint8_t> jpeg, ImageView<Rgba8> rgba) {
    tjhandle h = handles().decompress;
    if (!h || !is_one_jpeg(jpeg)) return false;
    int width = 0, height = 0, samp = 0, colorspace = 0;
    if (tjDecompressHeader3(h, jpeg.data(), static_cast<unsigned long>(jpeg.size()), &width, &height, &samp, &colorspace) != 0)
        return false;
    if (width != rgba.width || height != rgba.height) return false;
    // TJPF_RGBA fills alpha with 0xFF, as the protocol says a JPEG tile's alpha decodes.
    return tjDecompress2(h, jpeg.data(), static_cast<unsigned long>(jpeg.size()), reinterpret_cast<unsigned char*>(rgba.data),
                         rgba.width, int(rgba.stride * 4), rgba.height, TJPF_RGBA, 0) == 0;
}

}  // namespace hrr::protocol::codec
