// codec_bench: every colour and depth codec and chain of HRR/1 on the same
// frames, with the columns of the Vistle paper's Table 1 (000_…): error
// (PSNR, max |error|, background flips), compression and decompression rate
// in MPix/s on one thread and on all, and relative size alone, +LZ4, +Zstd.
// Baselines measured in the same run: memcpy, LZ4 and Zstd on the raw depth;
// our JPEG, LZ4 and Zstd stages against TurboJPEG, LZ4 and Zstd called directly
// on the same tiles, 7 interleaved repetitions each; and the lossy depth
// codecs' error in eye space at three far/near ratios in both conventions.
//
//   build/bin/codec_bench --benchmark_out=bench/results/codec_bench.json --benchmark_out_format=json
//   python3 bench/report_codecs.py bench/results/codec_bench.json   (table + plot)
#include <benchmark/benchmark.h>
#include <lz4.h>
#include <turbojpeg.h>
#include <zstd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>

#include "bench/bench_inputs.hpp"
#ifdef HRR_BENCH_HAVE_RENDERER
#include "bench/cfd_input.hpp"
#endif
#include "common/concurrency/thread_pool.hpp"
#include "common/image/png_writer.hpp"
#include "gateway/codec_settings.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "protocol/codec/depth_quant.hpp"
#include "protocol/codec/frame_encoder.hpp"
#include "protocol/codec/tile_codec.hpp"

using namespace hrr;
using namespace hrr::protocol;
using namespace hrr::protocol::codec;
using hrr::bench::BenchInput;

namespace {

constexpr int frame_size = 1440;  // the seeds' reference view
constexpr int tile_size = 256;

struct TileRect {
    int x, y, w, h;
};
std::vector<TileRect> tiles_of(int width, int height) {
    std::vector<TileRect> out;
    for (int y = 0; y < height; y += tile_size)
        for (int x = 0; x < width; x += tile_size) out.push_back({x, y, std::min(tile_size, width - x), std::min(tile_size, height - y)});
    return out;
}

ThreadPool& pool(unsigned threads) {
    static ThreadPool one(1), all(0);
    return threads == 1 ? one : all;
}

#ifdef HRR_BENCH_HAVE_RENDERER
// The motorbike, loaded once; null where openfoam-examples is not installed.
const bench::CfdScene* cfd_scene() {
    static const std::unique_ptr<bench::CfdScene> scene = [] {
        const char* mesh = std::getenv("HRR_BENCH_MESH");
        return bench::CfdScene::load(mesh ? mesh : bench::default_cfd_mesh());
    }();
    return scene.get();
}
#endif

std::vector<std::unique_ptr<BenchInput>>& inputs() {
    static std::vector<std::unique_ptr<BenchInput>> list = [] {
        std::vector<std::unique_ptr<BenchInput>> v;
#ifdef HRR_BENCH_HAVE_RENDERER
        if (const bench::CfdScene* scene = cfd_scene()) {
            v.push_back(std::make_unique<BenchInput>(scene->render(bench::overview_camera(), frame_size)));
            v.push_back(std::make_unique<BenchInput>(scene->render(bench::closeup_camera(), frame_size)));
        }
#endif
        v.push_back(std::make_unique<BenchInput>(bench::sphere_input(frame_size)));
        v.push_back(std::make_unique<BenchInput>(bench::staircase_input(frame_size)));
        v.push_back(std::make_unique<BenchInput>(bench::noise_input(frame_size)));
        // HRR_BENCH_SNAPSHOTS=DIR writes each input's colour and depth as PNG, to see what was measured.
        if (const char* dir = std::getenv("HRR_BENCH_SNAPSHOTS"))
            for (const auto& in : v) {
                write_png(std::filesystem::path(dir) / (in->name + "-color.png"), in->color.view());
                write_depth_png(std::filesystem::path(dir) / (in->name + "-depth.png"), in->depth.view(), far_depth(in->convention));
            }
        return v;
    }();
    return list;
}

struct Setting {
    std::string name;
    LayerEncoding encoding;
};

std::vector<Setting> depth_settings() {
    auto make = [](std::string name, Codec c, double zfp = 0) {
        LayerEncoding e;
        e.codec = c;
        e.zfp_parameter = zfp;
        return Setting{std::move(name), e};
    };
    return {make("F32", Codec::f32),
            make("U24", Codec::u24),
            make("QUANT24", Codec::quant24),
            make("QUANT16", Codec::quant16),
            make("zfp prec 16", Codec::zfp, 16),
            make("zfp accu 1/1024", Codec::zfp, 1.0 / 1024),
            make("zfp fixed 6", Codec::zfp, -6),
            make("zfp reversible", Codec::zfp, 0)};
}

std::vector<Setting> color_settings() {
    auto jpeg = [](std::string name, int q, JpegSubsampling s) {
        LayerEncoding e;
        e.codec = Codec::jpeg;
        e.jpeg_quality = q;
        e.jpeg_subsampling = s;
        return Setting{std::move(name), e};
    };
    LayerEncoding raw;
    raw.codec = Codec::rgba8;
    return {Setting{"RGBA8", raw},
            jpeg("JPEG q90 4:4:4", 90, JpegSubsampling::s444),
            jpeg("JPEG q90 4:2:2", 90, JpegSubsampling::s422),
            jpeg("JPEG q90 4:2:0", 90, JpegSubsampling::s420),
            jpeg("JPEG q50 4:4:4", 50, JpegSubsampling::s444),
            jpeg("JPEG q100 4:4:4", 100, JpegSubsampling::s444)};
}

const char* entropy_name(Entropy e) { return e == Entropy::none ? "none" : e == Entropy::lz4 ? "LZ4" : "Zstd"; }

// Encodes a whole frame tile by tile; what the timed loops and the error measurement share.
std::vector<EncodedTile> encode_frame(const BenchInput& in, Layer layer, const LayerEncoding& e, ThreadPool& p) {
    const auto rects = tiles_of(in.depth.width(), in.depth.height());
    std::vector<EncodedTile> out(rects.size());
    p.parallel_for(rects.size(), [&](std::size_t i) {
        const auto& r = rects[i];
        out[i] = layer == Layer::depth ? encode_depth(in.depth.view().sub(r.x, r.y, r.w, r.h), in.convention, e)
                                       : encode_color(in.color.view().sub(r.x, r.y, r.w, r.h), e);
    });
    return out;
}

std::vector<Tile> as_tiles(const std::vector<EncodedTile>& encoded, Layer layer, const LayerEncoding& e, int width, int height) {
    const auto rects = tiles_of(width, height);
    std::vector<Tile> tiles(rects.size());
    for (std::size_t i = 0; i < rects.size(); ++i) {
        Tile& t = tiles[i];
        t.layer = layer;
        t.codec = e.codec;
        t.entropy = encoded[i].entropy;
        t.jpeg_subsampling = e.jpeg_subsampling;
        t.x = std::uint16_t(rects[i].x);
        t.y = std::uint16_t(rects[i].y);
        t.w = std::uint16_t(rects[i].w);
        t.h = std::uint16_t(rects[i].h);
        t.raw_size = encoded[i].raw_size;
        t.data = encoded[i].data;
    }
    return tiles;
}

void decode_frame(const std::vector<Tile>& tiles, const BenchInput& in, Image<Rgba8>& color, Image<float>& depth, ThreadPool& p) {
    p.parallel_for(tiles.size(), [&](std::size_t i) {
        const Tile& t = tiles[i];
        auto error = t.layer == Layer::depth ? decode_depth(t, in.convention, depth.view().sub(t.x, t.y, t.w, t.h))
                                             : decode_color(t, color.view().sub(t.x, t.y, t.w, t.h));
        if (error) throw std::runtime_error(error->text);
    });
}

struct Quality {
    double psnr_db = 0, max_abs_error = 0, background_flips = 0;
    double rel_size = 0, rel_size_lz4 = 0, rel_size_zstd = 0;
};

std::size_t wire_bytes(const std::vector<EncodedTile>& tiles) {
    std::size_t n = 0;
    for (const auto& t : tiles) n += t.data.size();
    return n;
}
std::size_t raw_bytes(const std::vector<EncodedTile>& tiles) {
    std::size_t n = 0;
    for (const auto& t : tiles) n += t.raw_size;
    return n;
}

// The frame as its receiver decodes it after encoding with `e` and no entropy stage (the stages are lossless).
struct Decoded {
    Image<Rgba8> color;
    Image<float> depth;
};
Decoded decode_plain(const BenchInput& in, Layer layer, const std::vector<EncodedTile>& plain, LayerEncoding e) {
    e.entropy = Entropy::none;
    Decoded out{Image<Rgba8>(in.color.width(), in.color.height()), Image<float>(in.depth.width(), in.depth.height())};
    decode_frame(as_tiles(plain, layer, e, in.depth.width(), in.depth.height()), in, out.color, out.depth, pool(0));
    return out;
}

Quality measure(const BenchInput& in, Layer layer, LayerEncoding e) {
    Quality q;
    const double original = double(in.depth.size()) * 4;  // F32 depth, RGBA8 colour
    e.entropy = Entropy::none;
    const auto plain = encode_frame(in, layer, e, pool(0));
    q.rel_size = 100.0 * double(raw_bytes(plain)) / original;
    e.entropy = Entropy::lz4;
    q.rel_size_lz4 = 100.0 * double(wire_bytes(encode_frame(in, layer, e, pool(0)))) / original;
    e.entropy = Entropy::zstd;
    q.rel_size_zstd = 100.0 * double(wire_bytes(encode_frame(in, layer, e, pool(0)))) / original;
    const auto [color, depth] = decode_plain(in, layer, plain, e);
    double se = 0;
    if (layer == Layer::depth) {
        for (std::size_t i = 0; i < depth.size(); ++i) {
            const double a = in.depth.data()[i], b = depth.data()[i];
            se += (a - b) * (a - b);
            q.max_abs_error = std::max(q.max_abs_error, std::abs(a - b));
            q.background_flips += is_background(in.depth.data()[i], in.convention) != (depth.data()[i] == far_depth(in.convention));
        }
        const double mse = se / double(depth.size());
        q.psnr_db = mse == 0 ? INFINITY : 10 * std::log10(1.0 / mse);
    } else {
        for (std::size_t i = 0; i < color.size(); ++i) {
            const Rgba8 a = in.color.data()[i], b = color.data()[i];
            for (auto [x, y] : {std::pair{a.r, b.r}, {a.g, b.g}, {a.b, b.b}}) {
                se += (double(x) - y) * (double(x) - y);
                q.max_abs_error = std::max(q.max_abs_error, std::abs(double(x) - y));
            }
        }
        const double mse = se / (3.0 * double(color.size()));
        q.psnr_db = mse == 0 ? INFINITY : 10 * std::log10(255.0 * 255.0 / mse);
    }
    return q;
}

void set_quality(benchmark::State& state, const Quality& q) {
    state.counters["psnr_db"] = std::isinf(q.psnr_db) ? 999.0 : q.psnr_db;
    state.counters["max_abs_error"] = q.max_abs_error;
    state.counters["background_flips"] = q.background_flips;
    state.counters["rel_size_pct"] = q.rel_size;
    state.counters["rel_size_lz4_pct"] = q.rel_size_lz4;
    state.counters["rel_size_zstd_pct"] = q.rel_size_zstd;
}

void set_rate(benchmark::State& state, double pixels) {
    state.counters["MPix/s"] = benchmark::Counter(pixels / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

void register_codec(const BenchInput& in, Layer layer, const Setting& s) {
    const std::string layer_name = layer == Layer::depth ? "depth" : "color";
    auto quality = std::make_shared<Quality>(measure(in, layer, s.encoding));
    for (Entropy entropy : {Entropy::none, Entropy::lz4, Entropy::zstd}) {
        if (s.encoding.codec == Codec::jpeg && entropy != Entropy::none) continue;  // JPEG is entropy-coded already
        LayerEncoding e = s.encoding;
        e.entropy = entropy;
        // All cores for the codec alone; its entropy chains on one core (what the tables show).
        for (unsigned threads : entropy == Entropy::none ? std::vector<unsigned>{1u, 0u} : std::vector<unsigned>{1u}) {
            const std::string tail = std::string("|") + entropy_name(entropy) + "|threads:" + (threads == 1 ? "1" : "all");
            const std::string base = layer_name + "|" + in.name + "|" + s.name;
            benchmark::RegisterBenchmark((base + "|encode" + tail).c_str(), [&in, layer, e, threads, quality](benchmark::State& st) {
                for (auto _ : st) benchmark::DoNotOptimize(encode_frame(in, layer, e, pool(threads)));
                set_rate(st, double(in.depth.size()));
                set_quality(st, *quality);
            })->UseRealTime()->Unit(benchmark::kMillisecond);
            benchmark::RegisterBenchmark((base + "|decode" + tail).c_str(), [&in, layer, e, threads, quality](benchmark::State& st) {
                const auto tiles = as_tiles(encode_frame(in, layer, e, pool(0)), layer, e, in.depth.width(), in.depth.height());
                Image<Rgba8> color(in.color.width(), in.color.height());
                Image<float> depth(in.depth.width(), in.depth.height());
                for (auto _ : st) decode_frame(tiles, in, color, depth, pool(threads));
                set_rate(st, double(in.depth.size()));
                set_quality(st, *quality);
            })->UseRealTime()->Unit(benchmark::kMillisecond);
        }
    }
}

// ---- baselines, same buffers, same run -----------------------------------------

void register_baselines(const BenchInput& in) {
    const double pixels = double(in.depth.size());
    const std::string base = "baseline|" + in.name + "|";
    benchmark::RegisterBenchmark((base + "memcpy depth").c_str(), [&in, pixels](benchmark::State& st) {
        std::vector<float> copy(in.depth.size());
        for (auto _ : st) {
            std::memcpy(copy.data(), in.depth.data(), copy.size() * 4);
            benchmark::ClobberMemory();
        }
        set_rate(st, pixels);
    })->UseRealTime()->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((base + "LZ4 raw depth|encode").c_str(), [&in, pixels](benchmark::State& st) {
        const int n = int(in.depth.size() * 4);
        std::vector<char> out(std::size_t(LZ4_compressBound(n)));
        int size = 0;
        for (auto _ : st) size = LZ4_compress_default(reinterpret_cast<const char*>(in.depth.data()), out.data(), n, int(out.size()));
        set_rate(st, pixels);
        st.counters["rel_size_pct"] = 100.0 * size / n;
    })->UseRealTime()->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((base + "Zstd raw depth|encode").c_str(), [&in, pixels](benchmark::State& st) {
        const std::size_t n = in.depth.size() * 4;
        std::vector<char> out(ZSTD_compressBound(n));
        ZSTD_CCtx* cctx = ZSTD_createCCtx();
        std::size_t size = 0;
        for (auto _ : st) size = ZSTD_compressCCtx(cctx, out.data(), out.size(), in.depth.data(), n, 1);
        ZSTD_freeCCtx(cctx);
        set_rate(st, pixels);
        st.counters["rel_size_pct"] = 100.0 * double(size) / double(n);
    })->UseRealTime()->Unit(benchmark::kMillisecond);
}

// ---- our stages against the libraries they wrap ------------------------------------
//
// Ours and the library on the same tiles in the same benchmark, alternating
// every iteration (and which of the two goes first), so that both meet the
// same machine state; each repetition yields one ratio. Seven repetitions,
// interleaved with everything else by --benchmark_enable_random_interleaving,
// give its min / median / max.

constexpr int wrapper_repetitions = 7;

using Work = std::function<void()>;
struct WrapperPair {
    Work ours, library;
};

double seconds_of(const Work& work) {
    const auto start = std::chrono::steady_clock::now();
    work();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double maximum(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// `prepare` runs once per repetition, outside the timing, and returns the two sides.
void register_wrapper_pair(const BenchInput& in, const std::string& stage, std::function<WrapperPair()> prepare) {
    const double pixels = double(in.depth.size());
    benchmark::RegisterBenchmark(("wrapper|" + in.name + "|" + stage).c_str(), [pixels, prepare](benchmark::State& st) {
        const WrapperPair pair = prepare();
        double ours = 0, library = 0;
        bool ours_first = false;
        for (auto _ : st) {
            ours_first = !ours_first;
            if (ours_first) ours += seconds_of(pair.ours);
            library += seconds_of(pair.library);
            if (!ours_first) ours += seconds_of(pair.ours);
        }
        const double frames = double(st.iterations());
        st.counters["ours_MPix/s"] = pixels * frames / ours / 1e6;
        st.counters["library_MPix/s"] = pixels * frames / library / 1e6;
        st.counters["ours_vs_library"] = library / ours;  // above 1: ours faster
    })
        ->Repetitions(wrapper_repetitions)
        ->ComputeStatistics("min", minimum)
        ->ComputeStatistics("max", maximum)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
}

LayerEncoding jpeg_q90_444() {
    LayerEncoding e;
    e.codec = Codec::jpeg;
    e.jpeg_quality = 90;
    e.jpeg_subsampling = JpegSubsampling::s444;
    return e;
}

// TurboJPEG's own calls for what jpeg_codec.cpp does: q90 4:4:4 from RGBX, to RGBA.
struct TurboJpeg {
    tjhandle compressor = tjInitCompress(), decompressor = tjInitDecompress();
    std::vector<unsigned char> buffer = std::vector<unsigned char>(tjBufSize(tile_size, tile_size, TJSAMP_444));
    TurboJpeg() = default;
    TurboJpeg(const TurboJpeg&) = delete;
    ~TurboJpeg() {
        tjDestroy(compressor);
        tjDestroy(decompressor);
    }
    void compress(const Image<Rgba8>& image, const TileRect& r) {
        unsigned char* dst = buffer.data();
        unsigned long size = buffer.size();
        tjCompress2(compressor, reinterpret_cast<const unsigned char*>(&image.at(r.x, r.y)), r.w, image.width() * 4, r.h, TJPF_RGBX, &dst,
                    &size, TJSAMP_444, 90, TJFLAG_NOREALLOC);
        benchmark::DoNotOptimize(size);
    }
    void decompress(std::span<const std::uint8_t> jpeg, Image<Rgba8>& image, const TileRect& r) {
        tjDecompress2(decompressor, jpeg.data(), jpeg.size(), reinterpret_cast<unsigned char*>(&image.at(r.x, r.y)), r.w,
                      image.width() * 4, r.h, TJPF_RGBA, 0);
    }
};

void register_jpeg_pairs(const BenchInput& in) {
    register_wrapper_pair(in, "JPEG q90 4:4:4 vs TurboJPEG|encode", [&in] {
        auto tj = std::make_shared<TurboJpeg>();
        const auto rects = tiles_of(in.color.width(), in.color.height());
        Work ours = [&in, rects] {
            for (const auto& r : rects) benchmark::DoNotOptimize(encode_color(in.color.view().sub(r.x, r.y, r.w, r.h), jpeg_q90_444()));
        };
        Work library = [&in, rects, tj] {
            for (const auto& r : rects) tj->compress(in.color, r);
        };
        return WrapperPair{ours, library};
    });
    register_wrapper_pair(in, "JPEG q90 4:4:4 vs TurboJPEG|decode", [&in] {
        auto tj = std::make_shared<TurboJpeg>();
        const auto rects = tiles_of(in.color.width(), in.color.height());
        const auto tiles = std::make_shared<std::vector<Tile>>(
            as_tiles(encode_frame(in, Layer::color, jpeg_q90_444(), pool(1)), Layer::color, jpeg_q90_444(), in.color.width(), in.color.height()));
        auto out = std::make_shared<Image<Rgba8>>(in.color.width(), in.color.height());
        Work ours = [tiles, out] {
            for (const Tile& t : *tiles)
                if (decode_color(t, out->view().sub(t.x, t.y, t.w, t.h))) std::abort();
        };
        Work library = [tiles, out, tj, rects] {
            for (std::size_t i = 0; i < rects.size(); ++i) tj->decompress((*tiles)[i].data, *out, rects[i]);
        };
        return WrapperPair{ours, library};
    });
}

// The libraries' own calls for what entropy.cpp does: LZ4 default, Zstd level 1.
struct EntropyLibraries {
    std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> cctx{ZSTD_createCCtx(), ZSTD_freeCCtx};
    std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx{ZSTD_createDCtx(), ZSTD_freeDCtx};
    std::vector<char> buffer = std::vector<char>(ZSTD_compressBound(tile_size * tile_size * 4));
    std::size_t compress(Entropy e, std::span<const std::uint8_t> in) {
        const char* src = reinterpret_cast<const char*>(in.data());
        if (e == Entropy::lz4) return std::size_t(LZ4_compress_default(src, buffer.data(), int(in.size()), int(buffer.size())));
        return ZSTD_compressCCtx(cctx.get(), buffer.data(), buffer.size(), src, in.size(), 1);
    }
    void decompress(Entropy e, const std::vector<std::uint8_t>& packed, std::span<std::uint8_t> out) {
        if (e == Entropy::lz4)
            benchmark::DoNotOptimize(LZ4_decompress_safe(reinterpret_cast<const char*>(packed.data()), reinterpret_cast<char*>(out.data()),
                                                         int(packed.size()), int(out.size())));
        else
            benchmark::DoNotOptimize(ZSTD_decompressDCtx(dctx.get(), out.data(), out.size(), packed.data(), packed.size()));
    }
};

void register_entropy_pairs(const BenchInput& in) {
    for (Entropy e : {Entropy::lz4, Entropy::zstd}) {
        const std::string stage = std::string(entropy_name(e)) + " on QUANT24 tiles vs " + entropy_name(e);
        // What the stage gets: QUANT24 tiles of this input, and each packed by the library.
        auto quant_tiles = [&in] {
            LayerEncoding q;
            q.codec = Codec::quant24;
            return std::make_shared<std::vector<EncodedTile>>(encode_frame(in, Layer::depth, q, pool(1)));
        };
        register_wrapper_pair(in, stage + "|encode", [e, quant_tiles] {
            const auto raw = quant_tiles();
            auto lib = std::make_shared<EntropyLibraries>();
            auto scratch = std::make_shared<ScratchBuffer>();
            Work ours = [raw, scratch, e] {
                for (const auto& t : *raw) benchmark::DoNotOptimize(entropy_encode(e, t.data, EntropyLevel{}, *scratch));
            };
            Work library = [raw, lib, e] {
                for (const auto& t : *raw) benchmark::DoNotOptimize(lib->compress(e, t.data));
            };
            return WrapperPair{ours, library};
        });
        register_wrapper_pair(in, stage + "|decode", [e, quant_tiles] {
            const auto raw = quant_tiles();
            auto lib = std::make_shared<EntropyLibraries>();
            auto packed = std::make_shared<std::vector<std::vector<std::uint8_t>>>();
            for (const auto& t : *raw) {
                const std::size_t n = lib->compress(e, t.data);
                packed->emplace_back(lib->buffer.data(), lib->buffer.data() + n);
            }
            auto out = std::make_shared<std::vector<std::uint8_t>>(tile_size * tile_size * 4);
            Work ours = [raw, packed, out, e] {
                for (std::size_t i = 0; i < raw->size(); ++i)
                    if (!entropy_decode(e, (*packed)[i], std::span(*out).first((*raw)[i].data.size()))) std::abort();
            };
            Work library = [raw, packed, out, lib, e] {
                for (std::size_t i = 0; i < raw->size(); ++i) lib->decompress(e, (*packed)[i], std::span(*out).first((*raw)[i].data.size()));
            };
            return WrapperPair{ours, library};
        });
    }
}

// ---- depth error in eye space -------------------------------------------------------
//
// Window-depth PSNR says little about what a viewer sees: the same window
// error is a hair near the camera and metres far away, and reversed depth
// spends its levels differently. So the lossy codecs' errors, unprojected to
// eye-space depth with the view's own near and far, on surface pixels.

struct EyeSpaceError {
    double max_abs = 0, rms_abs = 0, max_rel = 0, rms_rel = 0;  // eye depth in mesh units; relative to the eye depth
    double window_psnr_db = 0, background_flips = 0;
};

EyeSpaceError eye_space_error(const BenchInput& in, const LayerEncoding& e) {
    const auto decoded = decode_plain(in, Layer::depth, encode_frame(in, Layer::depth, e, pool(0)), e).depth;
    EyeSpaceError err;
    double window_se = 0, abs_se = 0, rel_se = 0;
    std::size_t surface = 0;
    for (std::size_t i = 0; i < in.depth.size(); ++i) {
        const float original = in.depth.data()[i], got = decoded.data()[i];
        window_se += (double(original) - got) * (double(original) - got);
        err.background_flips += is_background(original, in.convention) != (got == far_depth(in.convention));
        if (is_background(original, in.convention)) continue;
        const double z = bench::eye_depth(original, in.convention, in.near, in.far);
        const double error = std::abs(bench::eye_depth(got, in.convention, in.near, in.far) - z);
        err.max_abs = std::max(err.max_abs, error);
        err.max_rel = std::max(err.max_rel, error / z);
        abs_se += error * error;
        rel_se += (error / z) * (error / z);
        ++surface;
    }
    err.rms_abs = std::sqrt(abs_se / double(std::max<std::size_t>(surface, 1)));
    err.rms_rel = std::sqrt(rel_se / double(std::max<std::size_t>(surface, 1)));
    const double mse = window_se / double(in.depth.size());
    err.window_psnr_db = mse == 0 ? 999.0 : 10 * std::log10(1.0 / mse);
    return err;
}

bool is_lossless(const LayerEncoding& e) { return e.codec == Codec::f32 || (e.codec == Codec::zfp && e.zfp_parameter == 0); }

#ifdef HRR_BENCH_HAVE_RENDERER
// The surface-filled close-up in both conventions at three far/near ratios. The errors are
// computed here, once; each "benchmark" only reports them (one iteration, nothing timed).
void register_eye_space_errors(const bench::CfdScene& scene) {
    for (auto c : {DepthConvention::standard, DepthConvention::reversed})
        for (double ratio : {1e2, 1e4, 1e6}) {
            const BenchInput in = scene.render(bench::closeup_camera(), frame_size, c, ratio);
            char ratio_name[16];
            std::snprintf(ratio_name, sizeof ratio_name, "%.0e", ratio);
            for (const Setting& s : depth_settings()) {
                if (is_lossless(s.encoding)) continue;
                const EyeSpaceError err = eye_space_error(in, s.encoding);
                const std::string name = "eyespace|" + in.name + "|" + (c == DepthConvention::standard ? "standard" : "reversed") + "|" +
                                         ratio_name + "|" + s.name;
                benchmark::RegisterBenchmark(name.c_str(), [err](benchmark::State& st) {
                    for (auto _ : st) benchmark::DoNotOptimize(err);
                    st.counters["eye_max_abs"] = err.max_abs;
                    st.counters["eye_rms_abs"] = err.rms_abs;
                    st.counters["eye_max_rel"] = err.max_rel;
                    st.counters["eye_rms_rel"] = err.rms_rel;
                    st.counters["psnr_db"] = err.window_psnr_db;
                    st.counters["background_flips"] = err.background_flips;
                })->Iterations(1)->Repetitions(1);
            }
        }
}
#endif

// The encoding target: one 1440×1440 RGB-D frame, JPEG q90 4:4:4 + QUANT24+LZ4, on all cores.
void register_frame_encode(const BenchInput& in) {
    for (unsigned threads : {1u, 0u}) {
        benchmark::RegisterBenchmark(("frame|" + in.name + "|JPEG q90 4:4:4 + QUANT24+LZ4|encode|threads:" + (threads == 1 ? "1" : "all")).c_str(),
                                     [&in, threads](benchmark::State& st) {
                                         FrameEncoder encoder(pool(threads));
                                         // The display system's codecs; each frame coded whole (one image, again and again).
                                         CodecSettings s = gateway::display_codec_settings();
                                         s.tile_flags_allowed = tile_flag::background;
                                         s.tile_size = tile_size;
                                         encoder.set_settings(s);
                                         ViewSpec view;
                                         view.width = view.height = frame_size;
                                         view.depth_convention = in.convention;
                                         FrameEncodeStats stats;
                                         std::uint64_t id = 0;
                                         for (auto _ : st)
                                             benchmark::DoNotOptimize(encoder.encode_view(++id, view, in.color.view(), in.depth.view(), Rgba8{}, &stats));
                                         set_rate(st, double(in.depth.size()));
                                         st.counters["frame_bytes"] = double(stats.encoded_bytes);
                                         st.counters["background_tiles"] = stats.background_tiles;
                                     })
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
    }
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("depth_kernel", depth_kernel_name());
    benchmark::AddCustomContext("frame", std::to_string(frame_size) + "x" + std::to_string(frame_size) + ", tiles " +
                                             std::to_string(tile_size));
    for (const auto& in : inputs()) {
        benchmark::AddCustomContext("input " + in->name, in->description);
        register_baselines(*in);
        register_jpeg_pairs(*in);
        register_entropy_pairs(*in);
        register_frame_encode(*in);
        for (const auto& s : depth_settings()) register_codec(*in, Layer::depth, s);
        for (const auto& s : color_settings()) register_codec(*in, Layer::color, s);
    }
#ifdef HRR_BENCH_HAVE_RENDERER
    if (const bench::CfdScene* scene = cfd_scene()) register_eye_space_errors(*scene);
#endif
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
