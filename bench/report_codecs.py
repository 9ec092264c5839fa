#!/usr/bin/env python3
"""Turns codec_bench's Google Benchmark JSON into Markdown tables (error beside
cost, as the Vistle paper's Table 1), a target check, and a PNG plot of error
against run time. Rewrites the codec section of bench/RESULTS.md.

usage: report_codecs.py RESULTS_JSON [--results bench/RESULTS.md] [--plot bench/results/codec_error_vs_time.png]
"""
import argparse
import json
import math
import os
import re
import sys
from collections import defaultdict

from results_md import replace_section

TARGETS = {
    "quant24_encode": 600.0,   # MPix/s per core, from f32 window depth
    "quant24_decode": 1000.0,  # MPix/s per core, to f32
    "stage_overhead": 0.10,    # JPEG / LZ4 / Zstd stages within 10 % of calling the library directly
    "frame_ms": 10.0,          # 1440x1440 RGB-D, JPEG q90 4:4:4 + QUANT24+LZ4, all cores
}
# The seeds' figures (000_ Table 1 on a 2.6 GHz Sandy Bridge core; 001_ section 5.2).
SEEDS = {
    "Quant (000_ Table 1)": (72.8, 101.0, 86.9, 25.0, 17.8, 16.7),
    "zfp prec (000_ Table 1)": (27.2, 74.4, 87.7, 12.6, 7.0, 6.2),
    "zfp accu (000_ Table 1)": (27.0, 74.0, 88.7, 12.7, 7.1, 6.2),
    "zfp fixed (000_ Table 1)": (17.7, 45.3, 71.0, 25.0, 17.9, 14.8),
    "raw/memcpy (000_ Table 1)": (39.0, 1726.3, None, 100.0, 102.3, 99.4),
}


DEPTH_ORDER = ["F32", "U24", "QUANT24", "QUANT16", "zfp prec 16", "zfp accu 1/1024", "zfp fixed 6", "zfp reversible"]
COLOR_ORDER = ["RGBA8", "JPEG q90 4:4:4", "JPEG q90 4:2:2", "JPEG q90 4:2:0", "JPEG q50 4:4:4", "JPEG q100 4:4:4"]
INPUT_ORDER = ["motorbike", "sphere", "staircase", "noise"]


def rank(order, name):
    return order.index(name) if name in order else len(order)


def parse(path):
    data = json.load(open(path))
    rows = []
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") != "median":
                continue
            name = b["run_name"]
        else:
            name = b["name"]
        name = re.sub(r"/real_time$", "", name)
        rows.append((name.split("|"), b))
    return data["context"], rows


def fmt(v, digits=1):
    if v is None:
        return "–"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    if abs(v) >= 100:
        return f"{v:.0f}"
    return f"{v:.{digits}f}"


def fmt_psnr(v):
    return "∞ (lossless)" if v >= 999 else fmt(v)


def sci(v):
    return "0" if v == 0 else f"{v:.2e}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("json")
    ap.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "RESULTS.md"))
    ap.add_argument("--plot", default=os.path.join(os.path.dirname(__file__), "results", "codec_error_vs_time.png"))
    ap.add_argument("--command", default="./run bench")
    args = ap.parse_args()
    context, rows = parse(args.json)

    codec = defaultdict(dict)  # (layer, input, setting) -> {(direction, entropy, threads): bench}
    baseline, frame = {}, {}
    for parts, b in rows:
        if parts[0] in ("depth", "color"):
            layer, inp, setting, direction, entropy, threads = parts
            codec[(layer, inp, setting)][(direction, entropy, threads.split(":")[1])] = b
        elif parts[0] == "baseline":
            baseline[(parts[1], "|".join(parts[2:]))] = b
        elif parts[0] == "frame":
            frame[(parts[1], parts[2], parts[4].split(":")[1])] = b

    inputs = sorted({k[1] for k in codec}, key=lambda n: rank(INPUT_ORDER, n))
    codec = dict(sorted(codec.items(), key=lambda kv: (kv[0][0], rank(INPUT_ORDER, kv[0][1]),
                                                       rank(DEPTH_ORDER if kv[0][0] == "depth" else COLOR_ORDER, kv[0][2]))))
    baseline = dict(sorted(baseline.items(), key=lambda kv: (rank(INPUT_ORDER, kv[0][0]), kv[0][1])))
    frame = dict(sorted(frame.items(), key=lambda kv: (rank(INPUT_ORDER, kv[0][0]), kv[0][2])))
    out = []
    w = out.append
    w(f"Command: `{args.command}` (runs `build/bin/codec_bench`, then `bench/report_codecs.py`). "
      f"Machine: {context.get('num_cpus')} × {context.get('mhz_per_cpu')} MHz, run {context.get('date', '')[:16]}; "
      f"QUANT24 kernel: {context.get('quant24_kernel', '?')}; frames {context.get('frame', '?')}. "
      "Rates are MPix/s of the whole frame, tile by tile; `1t` one thread, `all` every core. "
      "Sizes are relative to 4 bytes/pixel (F32 depth, RGBA8 colour), on the wire (an entropy stage that saves nothing is dropped); "
      "the seeds' depth sizes are relative to 24-bit depth, so multiply ours by 4/3 to compare (QUANT24's fixed 18.75 % is their 25 %). "
      "`bg flips`: pixels that change between background and surface, the cause of reprojection's comet tails.")
    w("")
    for inp in inputs:
        desc = context.get(f"input {inp}", "")
        w(f"#### Depth — {inp}: {desc}")
        w("")
        w("| codec | PSNR dB | max \\|err\\| | bg flips | enc 1t | enc all | dec 1t | dec all | size % | +LZ4 % | +Zstd % | enc+LZ4 1t | dec+LZ4 1t | enc+Zstd 1t | dec+Zstd 1t |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for (layer, i, setting), r in codec.items():
            if layer != "depth" or i != inp:
                continue
            any_b = next(iter(r.values()))
            g = lambda d, e, t: r.get((d, e, t), {}).get("MPix/s")
            w(f"| {setting} | {fmt_psnr(any_b['psnr_db'])} | {sci(any_b['max_abs_error'])} | {int(any_b['background_flips'])} | "
              f"{fmt(g('encode','none','1'))} | {fmt(g('encode','none','all'))} | {fmt(g('decode','none','1'))} | {fmt(g('decode','none','all'))} | "
              f"{fmt(any_b['rel_size_pct'])} | {fmt(any_b['rel_size_lz4_pct'])} | {fmt(any_b['rel_size_zstd_pct'])} | "
              f"{fmt(g('encode','LZ4','1'))} | {fmt(g('decode','LZ4','1'))} | {fmt(g('encode','Zstd','1'))} | {fmt(g('decode','Zstd','1'))} |")
        w("")
    for inp in inputs:
        w(f"#### Colour — {inp}")
        w("")
        w("| codec | PSNR dB (RGB) | max \\|err\\| | enc 1t | enc all | dec 1t | dec all | size % | +LZ4 % | +Zstd % |")
        w("|---|---|---|---|---|---|---|---|---|---|")
        for (layer, i, setting), r in codec.items():
            if layer != "color" or i != inp:
                continue
            any_b = next(iter(r.values()))
            g = lambda d, t: r.get((d, "none", t), {}).get("MPix/s")
            w(f"| {setting} | {fmt_psnr(any_b['psnr_db'])} | {fmt(any_b['max_abs_error'], 0)} | {fmt(g('encode','1'))} | {fmt(g('encode','all'))} | "
              f"{fmt(g('decode','1'))} | {fmt(g('decode','all'))} | {fmt(any_b['rel_size_pct'])} | {fmt(any_b['rel_size_lz4_pct'])} | {fmt(any_b['rel_size_zstd_pct'])} |")
        w("")

    w("#### Baselines (same buffers, same run, one thread)")
    w("")
    w("| input | baseline | MPix/s | size % |")
    w("|---|---|---|---|")
    for (inp, name), b in baseline.items():
        w(f"| {inp} | {name.replace('|', ' ')} | {fmt(b.get('MPix/s'))} | {fmt(b.get('rel_size_pct'))} |")
    w("")
    w("#### Whole frame: 1440×1440 RGB-D, JPEG q90 4:4:4 + QUANT24+LZ4 (FrameEncoder, BACKGROUND allowed)")
    w("")
    w("| input | threads | ms / frame | MPix/s | bytes / frame | background tiles |")
    w("|---|---|---|---|---|---|")
    for (inp, setting, threads), b in frame.items():
        w(f"| {inp} | {threads} | {b['real_time']:.2f} | {fmt(b['MPix/s'])} | {int(b['frame_bytes'])} | {int(b['background_tiles'])} |")
    w("")

    # Targets, on the first input that is real geometry, else on the sphere.
    real = [i for i in inputs if i not in ("sphere", "staircase", "noise")]
    target_input = real[0] if real else "sphere"
    checks = []
    q = codec.get(("depth", target_input, "QUANT24"), {})
    enc = q.get(("encode", "none", "1"), {}).get("MPix/s")
    dec = q.get(("decode", "none", "1"), {}).get("MPix/s")
    if enc:
        checks.append(("QUANT24 compress, one core", f"≥ {TARGETS['quant24_encode']:.0f} MPix/s", f"{enc:.0f} MPix/s", enc >= TARGETS["quant24_encode"]))
    if dec:
        checks.append(("QUANT24 decompress, one core", f"≥ {TARGETS['quant24_decode']:.0f} MPix/s", f"{dec:.0f} MPix/s", dec >= TARGETS["quant24_decode"]))
    ours = codec.get(("color", target_input, "JPEG q90 4:4:4"), {})
    for direction in ("encode", "decode"):
        d = baseline.get((target_input, f"TurboJPEG direct q90 4:4:4|{direction}"), {}).get("MPix/s")
        o = ours.get((direction, "none", "1"), {}).get("MPix/s")
        if d and o:
            checks.append((f"JPEG stage {direction} vs TurboJPEG direct", "within 10 %", f"{o:.0f} vs {d:.0f} MPix/s ({100 * (o / d - 1):+.1f} %)", o >= d * (1 - TARGETS["stage_overhead"])))
    for e in ("LZ4", "Zstd"):
        d = baseline.get((target_input, f"{e} direct on QUANT24 tiles|encode"), {}).get("MPix/s")
        o = baseline.get((target_input, f"{e} stage on QUANT24 tiles|encode"), {}).get("MPix/s")
        if d and o:
            checks.append((f"{e} stage vs {e} direct (QUANT24 tiles)", "within 10 %", f"{o:.0f} vs {d:.0f} MPix/s ({100 * (o / d - 1):+.1f} %)", o >= d * (1 - TARGETS["stage_overhead"])))
    f = frame.get((target_input, "JPEG q90 4:4:4 + QUANT24+LZ4", "all"))
    if f:
        checks.append(("1440² frame encode, all cores", f"< {TARGETS['frame_ms']:.0f} ms", f"{f['real_time']:.2f} ms", f["real_time"] < TARGETS["frame_ms"]))
    w(f"#### Targets (input: {target_input})")
    w("")
    w("| what | target | measured | |")
    w("|---|---|---|---|")
    for what, target, got, ok in checks:
        w(f"| {what} | {target} | {got} | {'met' if ok else '**missed**'} |")
    w("")
    w("#### The seeds' figures, for comparison")
    w("")
    w("| seed row | comp MPix/s | decomp MPix/s | PSNR dB | size % | +LZ4 % | +Zstd % |")
    w("|---|---|---|---|---|---|---|")
    for name, (c, d, p, s, l, z) in SEEDS.items():
        w(f"| {name} | {c} | {d} | {fmt(p)} | {s} | {l} | {z} |")
    w("| CRESTA 001_ §5.2: JPEG q90 4:2:0 / Snappy / quant / unquant | 210 / 420 / 70 / – | – / – / – / 120 | quant 81.8 | JPEG 3 %, quant 25 % | | |")
    w("")
    w(f"![error against run time]({os.path.relpath(args.plot, os.path.dirname(args.results))})")
    section = "\n".join(out)

    plot(codec, args.plot)

    replace_section(args.results, "codec_bench", "Codecs (`bench/codec_bench`)", section)
    print(section)
    print(f"\nwrote {args.results} and {args.plot}")
    return 0 if all(ok for *_, ok in checks) else 1


def plot(codec, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    inputs = {k[1] for k in codec}
    shown = next((i for i in INPUT_ORDER if i in inputs), None)
    fig, axes = plt.subplots(1, 2, figsize=(15, 6.5))
    cmap = plt.get_cmap("tab10")
    for ax, layer, order, title in ((axes[0], "depth", DEPTH_ORDER, "Depth codecs"), (axes[1], "color", COLOR_ORDER, "Colour codecs")):
        points = []
        for (l, inp, setting), r in codec.items():
            if l != layer or inp != shown:
                continue
            any_b = next(iter(r.values()))
            for entropy, filled in (("none", True), ("LZ4", False)):
                e = r.get(("encode", entropy, "1"), {}).get("MPix/s")
                d = r.get(("decode", entropy, "1"), {}).get("MPix/s")
                if e and d:
                    points.append((setting, filled, 1000.0 / e + 1000.0 / d, any_b["psnr_db"]))
        lossy = [p[3] for p in points if p[3] < 999]
        top = (max(lossy) if lossy else 100) + 12
        for setting, filled, ms, psnr in points:
            colour = cmap(rank(order, setting) % 10)
            y = top if psnr >= 999 else psnr
            ax.scatter(ms, y, s=70, color=colour if filled else "none", edgecolors=colour, linewidths=1.5, zorder=3)
            if filled:
                ax.annotate(setting, (ms, y), textcoords="offset points", xytext=(6, 5), fontsize=9, color=colour)
        for setting in order:  # join each codec alone with its +LZ4 chain
            pair = [(ms, top if p >= 999 else p) for s_, f, ms, p in points if s_ == setting]
            if len(pair) == 2:
                ax.plot([pair[0][0], pair[1][0]], [pair[0][1], pair[1][1]], color=cmap(rank(order, setting) % 10), alpha=0.4, zorder=2)
        ax.axhline(top - 6, color="grey", lw=0.6, ls=":")
        ax.text(0.01, top - 4.5, "lossless above this line", transform=ax.get_yaxis_transform(), fontsize=8, color="grey")
        ax.set_xscale("log")
        ax.set_xlabel("encode + decode time per megapixel, one core, ms (log scale)")
        ax.set_ylabel("PSNR, dB (peak 1)" if layer == "depth" else "PSNR over RGB, dB (peak 255)")
        ax.set_title(f"{title} on '{shown}': filled = codec alone, hollow = + LZ4")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("HRR/1 codecs, 1440×1440 frames in 256² tiles: up and to the left is better")
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    sys.exit(main())
