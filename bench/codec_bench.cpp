// codec_bench: every colour and depth codec and chain of HRR/1 on the same
// frames, with the columns of the Vistle paper's Table 1 (000_…): error
// (PSNR, max |error|, background flips), compression and decompression rate
// in MPix/s on one thread and on all, and relative size alone, +LZ4, +Zstd.
// Baselines measured in the same run: memcpy, LZ4 and Zstd on the raw depth,
// TurboJPEG, LZ4 and Zstd called directly on the same tiles.
//
//   build/bin/codec_bench --benchmark_out=bench/results/codec_bench.json --benchmark_out_format=json
//   python3 bench/report_codecs.py bench/results/codec_bench.json   (table + plot)
#include <benchmark/benchmark.h>
#include <lz4.h>
#include <turbojpeg.h>
#include <zstd.h>

#include <cmath>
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

std::vector<std::unique_ptr<BenchInput>>& inputs() {
    static std::vector<std::unique_ptr<BenchInput>> list = [] {
        std::vector<std::unique_ptr<BenchInput>> v;
#ifdef HRR_BENCH_HAVE_RENDERER
        const char* mesh = std::getenv("HRR_BENCH_MESH");
        if (auto cfd = bench::cfd_input(mesh ? mesh : bench::default_cfd_mesh(), frame_size))
            v.push_back(std::make_unique<BenchInput>(std::move(*cfd)));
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
    e.entropy = Entropy::none;
    Image<Rgba8> color(in.color.width(), in.color.height());
    Image<float> depth(in.depth.width(), in.depth.height());
    decode_frame(as_tiles(plain, layer, e, in.depth.width(), in.depth.height()), in, color, depth, pool(0));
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
        for (unsigned threads : {1u, 0u}) {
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
    // TurboJPEG, LZ4 and Zstd called directly on the same tiles, one thread: what our stages must come within 10 % of.
    benchmark::RegisterBenchmark((base + "TurboJPEG direct q90 4:4:4|encode").c_str(), [&in, pixels](benchmark::State& st) {
        tjhandle h = tjInitCompress();
        const auto rects = tiles_of(in.color.width(), in.color.height());
        std::vector<unsigned char> buffer(tjBufSize(tile_size, tile_size, TJSAMP_444));
        for (auto _ : st)
            for (const auto& r : rects) {
                unsigned char* dst = buffer.data();
                unsigned long size = buffer.size();
                tjCompress2(h, reinterpret_cast<const unsigned char*>(&in.color.at(r.x, r.y)), r.w, in.color.width() * 4, r.h,
                            TJPF_RGBX, &dst, &size, TJSAMP_444, 90, TJFLAG_NOREALLOC);
                benchmark::DoNotOptimize(size);
            }
        tjDestroy(h);
        set_rate(st, pixels);
    })->UseRealTime()->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((base + "TurboJPEG direct q90 4:4:4|decode").c_str(), [&in, pixels](benchmark::State& st) {
        tjhandle c = tjInitCompress(), d = tjInitDecompress();
        const auto rects = tiles_of(in.color.width(), in.color.height());
        std::vector<std::vector<unsigned char>> jpegs;
        for (const auto& r : rects) {
            std::vector<unsigned char> buffer(tjBufSize(r.w, r.h, TJSAMP_444));
            unsigned char* dst = buffer.data();
            unsigned long size = buffer.size();
            tjCompress2(c, reinterpret_cast<const unsigned char*>(&in.color.at(r.x, r.y)), r.w, in.color.width() * 4, r.h, TJPF_RGBX,
                        &dst, &size, TJSAMP_444, 90, TJFLAG_NOREALLOC);
            buffer.resize(size);
            jpegs.push_back(std::move(buffer));
        }
        Image<Rgba8> out(in.color.width(), in.color.height());
        for (auto _ : st)
            for (std::size_t i = 0; i < rects.size(); ++i)
                tjDecompress2(d, jpegs[i].data(), jpegs[i].size(), reinterpret_cast<unsigned char*>(&out.at(rects[i].x, rects[i].y)),
                              rects[i].w, out.width() * 4, rects[i].h, TJPF_RGBA, 0);
        tjDestroy(c);
        tjDestroy(d);
        set_rate(st, pixels);
    })->UseRealTime()->Unit(benchmark::kMillisecond);
    for (Entropy e : {Entropy::lz4, Entropy::zstd}) {
        benchmark::RegisterBenchmark((base + std::string(entropy_name(e)) + " direct on QUANT24 tiles|encode").c_str(),
                                     [&in, pixels, e](benchmark::State& st) {
                                         LayerEncoding q;
                                         q.codec = Codec::quant24;
                                         const auto raw = encode_frame(in, Layer::depth, q, pool(1));
                                         std::vector<char> out(ZSTD_compressBound(tile_size * tile_size * 4));
                                         ZSTD_CCtx* cctx = ZSTD_createCCtx();
                                         for (auto _ : st)
                                             for (const auto& t : raw) {
                                                 const char* src = reinterpret_cast<const char*>(t.data.data());
                                                 if (e == Entropy::lz4)
                                                     benchmark::DoNotOptimize(LZ4_compress_default(src, out.data(), int(t.data.size()), int(out.size())));
                                                 else
                                                     benchmark::DoNotOptimize(ZSTD_compressCCtx(cctx, out.data(), out.size(), src, t.data.size(), 1));
                                             }
                                         ZSTD_freeCCtx(cctx);
                                         set_rate(st, pixels);
                                     })
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark((base + std::string(entropy_name(e)) + " stage on QUANT24 tiles|encode").c_str(),
                                     [&in, pixels, e](benchmark::State& st) {
                                         LayerEncoding q;
                                         q.codec = Codec::quant24;
                                         const auto raw = encode_frame(in, Layer::depth, q, pool(1));
                                         ScratchBuffer out;
                                         for (auto _ : st)
                                             for (const auto& t : raw) benchmark::DoNotOptimize(entropy_encode(e, t.data, EntropyLevel{}, out));
                                         set_rate(st, pixels);
                                     })
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
    }
}

// The target of issue 3: one 1440×1440 RGB-D frame, JPEG q90 4:4:4 + QUANT24+LZ4, on all cores.
void register_frame_encode(const BenchInput& in) {
    for (unsigned threads : {1u, 0u}) {
        benchmark::RegisterBenchmark(("frame|" + in.name + "|JPEG q90 4:4:4 + QUANT24+LZ4|encode|threads:" + (threads == 1 ? "1" : "all")).c_str(),
                                     [&in, threads](benchmark::State& st) {
                                         FrameEncoder encoder(pool(threads));
                                         CodecSettings s;
                                         s.color_codec = Codec::jpeg;
                                         s.jpeg_quality = 90;
                                         s.depth_codec = Codec::quant24;
                                         s.depth_entropy = Entropy::lz4;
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
    benchmark::AddCustomContext("quant24_kernel", quant24_kernel_name());
    benchmark::AddCustomContext("frame", std::to_string(frame_size) + "x" + std::to_string(frame_size) + ", tiles " +
                                             std::to_string(tile_size));
    for (const auto& in : inputs()) {
        benchmark::AddCustomContext("input " + in->name, in->description);
        register_baselines(*in);
        register_frame_encode(*in);
        for (const auto& s : depth_settings()) register_codec(*in, Layer::depth, s);
        for (const auto& s : color_settings()) register_codec(*in, Layer::color, s);
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
