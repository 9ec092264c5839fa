// libFuzzer target: arbitrary TILEs, never validated first, straight into the
// tile decoders (tile_fuzz_input.hpp says how the bytes become a tile). Every
// decoder must check its own input: ASan and UBSan catch reads and writes out
// of bounds, a guard frame around the tile catches writes that stay inside our
// buffer but outside the tile, and the vector U24 and QUANT kernels must decode
// whatever they accept bit for bit as the plain reference does.
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "common/image/image.hpp"
#include "protocol/codec/depth_quant.hpp"
#include "protocol/codec/entropy.hpp"
#include "protocol/codec/raw_codecs.hpp"
#include "protocol/codec/tile_codec.hpp"
#include "tests/fuzz/tile_fuzz_input.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;

namespace {

constexpr int border = 2;
constexpr float depth_guard = -7.0f;
constexpr Rgba8 color_guard{7, 7, 7, 7};

template <class Pixel>
void abort_unless_border_intact(const Image<Pixel>& framed, int w, int h, Pixel guard) {
    for (int y = 0; y < framed.height(); ++y)
        for (int x = 0; x < framed.width(); ++x) {
            const bool inside = x >= border && x < border + w && y >= border && y < border + h;
            if (!inside && std::memcmp(&framed.at(x, y), &guard, sizeof(Pixel)) != 0) std::abort();
        }
}

bool has_vector_kernel(Codec codec) { return codec == Codec::u24 || codec == Codec::quant24 || codec == Codec::quant16; }

// What decode_depth accepted as U24 or QUANT, the plain reference must decode to the same bits.
void abort_unless_reference_agrees(const Tile& t, DepthConvention c, ImageView<const float> decoded) {
    std::vector<std::uint8_t> raw(t.raw_size);
    if (!entropy_decode(t.entropy, t.data, raw)) std::abort();  // decode_depth just decoded it
    Image<float> again(t.w, t.h);
    const bool accepted = t.codec == Codec::u24 ? reference::u24_decode(raw, again.view())
                                                : reference::quant_decode(t.codec == Codec::quant24 ? QuantKind::q24 : QuantKind::q16,
                                                                          raw, c, again.view());
    if (!accepted) std::abort();
    for (int y = 0; y < t.h; ++y)
        for (int x = 0; x < t.w; ++x)
            if (std::bit_cast<std::uint32_t>(decoded.at(x, y)) != std::bit_cast<std::uint32_t>(again.at(x, y))) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto input = fuzz::parse_tile_input({data, size});
    if (!input) return 0;
    const Tile& t = input->tile;
    if (t.layer == Layer::color) {
        Image<Rgba8> framed(t.w + 2 * border, t.h + 2 * border, color_guard);
        decode_color(t, framed.view().sub(border, border, t.w, t.h));
        abort_unless_border_intact(framed, t.w, t.h, color_guard);
        return 0;
    }
    Image<float> framed(t.w + 2 * border, t.h + 2 * border, depth_guard);
    const auto tile = framed.view().sub(border, border, t.w, t.h);
    const auto error = decode_depth(t, input->convention, tile);
    abort_unless_border_intact(framed, t.w, t.h, depth_guard);
    if (!error && has_vector_kernel(t.codec)) abort_unless_reference_agrees(t, input->convention, tile);
    return 0;
}
