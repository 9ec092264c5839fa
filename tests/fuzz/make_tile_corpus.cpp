// Writes fuzz_tile_decoder's seed corpus: valid tiles of every codec, every
// entropy stage and both depth conventions, at sizes with and without partial
// 4×4 blocks, in the fuzzer's input layout (tile_fuzz_input.hpp).
//
//   build-codecfuzz/bin/make_tile_corpus tests/fuzz/corpus/tile_decoder
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/tile_codec.hpp"
#include "tests/fuzz/tile_fuzz_input.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;

namespace {

// A lit ball on background: smooth surfaces, a silhouette, background around.
struct Scene {
    Image<Rgba8> color;
    Image<float> depth;
};
Scene ball(int w, int h, DepthConvention c) {
    Scene s{Image<Rgba8>(w, h), Image<float>(w, h)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = (x + 0.5) / w * 2 - 1, dy = (y + 0.5) / h * 2 - 1, r2 = dx * dx + dy * dy;
            const bool hit = r2 < 0.7;
            const double d = hit ? 0.6 - 0.2 * std::sqrt(0.7 - r2) : far_depth(c);
            s.depth.at(x, y) = static_cast<float>(hit && c == DepthConvention::reversed ? 1.0 - d : d);
            const auto shade = static_cast<std::uint8_t>(hit ? 80 + 150 * (1 - r2) : 20);
            s.color.at(x, y) = Rgba8{shade, std::uint8_t(shade / 2), std::uint8_t(255 - shade), 255};
        }
    return s;
}

struct Seed {
    const char* name;
    Layer layer;
    LayerEncoding encoding;
};

const char* entropy_name(Entropy e) { return e == Entropy::none ? "none" : e == Entropy::lz4 ? "lz4" : "zstd"; }

std::vector<Seed> seeds() {
    auto make = [](const char* name, Layer layer, Codec codec, double zfp = 0) {
        LayerEncoding e;
        e.codec = codec;
        e.zfp_parameter = zfp;
        e.jpeg_quality = 80;
        return Seed{name, layer, e};
    };
    return {make("rgba8", Layer::color, Codec::rgba8),           make("jpeg", Layer::color, Codec::jpeg),
            make("f32", Layer::depth, Codec::f32),               make("u24", Layer::depth, Codec::u24),
            make("quant24", Layer::depth, Codec::quant24),       make("quant16", Layer::depth, Codec::quant16),
            make("zfp-reversible", Layer::depth, Codec::zfp, 0), make("zfp-precision16", Layer::depth, Codec::zfp, 16),
            make("zfp-accuracy", Layer::depth, Codec::zfp, 1.0 / 1024), make("zfp-rate8", Layer::depth, Codec::zfp, -8)};
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    int written = 0;
    for (const Seed& seed : seeds())
        for (Entropy entropy : {Entropy::none, Entropy::lz4, Entropy::zstd})
            for (DepthConvention c : {DepthConvention::standard, DepthConvention::reversed})
                for (auto [w, h] : {std::pair{16, 16}, {13, 7}}) {
                    if (seed.layer == Layer::color && c == DepthConvention::reversed) continue;  // colour has no convention
                    const Scene scene = ball(w, h, c);
                    LayerEncoding e = seed.encoding;
                    e.entropy = entropy;
                    const EncodedTile encoded = seed.layer == Layer::color ? encode_color(scene.color.view(), e)
                                                                           : encode_depth(scene.depth.view(), c, e);
                    if (encoded.entropy != entropy) continue;  // the stage saved nothing: the seed would repeat another
                    Tile t;
                    t.layer = seed.layer;
                    t.codec = e.codec;
                    t.entropy = encoded.entropy;
                    t.w = std::uint16_t(w);
                    t.h = std::uint16_t(h);
                    t.raw_size = encoded.raw_size;
                    t.data = encoded.data;
                    const std::string name = std::string(seed.name) + "-" + entropy_name(entropy) + "-" +
                                             (c == DepthConvention::standard ? "standard" : "reversed") + "-" + std::to_string(w) +
                                             "x" + std::to_string(h);
                    const auto bytes = fuzz::to_tile_input(t, c);
                    std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
                    ++written;
                }
    std::printf("wrote %d seeds to %s\n", written, dir.c_str());
    return 0;
}
