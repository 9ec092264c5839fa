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

# Rates per core (one thread), judged on the surface-filled input: where every
# block is surface, no codec can skip its work.
RATE_TARGETS = [  # (codec, direction, MPix/s)
    ("QUANT24", "encode", 600.0),
    ("QUANT24", "decode", 1000.0),
    ("QUANT16", "encode", 600.0),
    ("U24", "encode", 600.0),
]
TARGET_INPUT = "motorbike-closeup"
STAGE_OVERHEAD = 0.10  # JPEG / LZ4 / Zstd stages within 10 % of calling the library directly
FRAME_MS = 10.0        # 1440x1440 RGB-D, JPEG q90 4:4:4 + QUANT24+LZ4, all cores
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
INPUT_ORDER = ["motorbike-closeup", "motorbike", "sphere", "staircase", "noise"]
LOSSY_DEPTH_ORDER = [s for s in DEPTH_ORDER if s not in ("F32", "zfp reversible")]


def rank(order, name):
    return order.index(name) if name in order else len(order)


def parse(path):
    """Median rows (or the single run), each with its min / max aggregates where the benchmark computed them."""
    data = json.load(open(path))
    rows, spread = [], defaultdict(dict)
    for b in data["benchmarks"]:
        name = b["run_name"] if b.get("run_type") == "aggregate" else b["name"]
        name = re.sub(r"/(real_time|iterations:\d+|repeats:\d+)", "", name)
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") in ("min", "max"):
                spread[name][b["aggregate_name"]] = b
            if b.get("aggregate_name") != "median":
                continue
        rows.append((name, b))
    return data["context"], [(name.split("|"), dict(b, spread=spread.get(name, {}))) for name, b in rows]


def wrapper_verdict(median):
    """Two-sided: a wrapper cannot be faster than the library it calls, so above 1 is noise."""
    if median < 1 - STAGE_OVERHEAD:
        return f"**slower than the library by {100 * (1 - median):.1f} %: failure**", False
    if median > 1:
        return f"parity (+{100 * (median - 1):.1f} % is noise: a wrapper cannot beat the library it calls)", True
    return f"within 10 % ({100 * (median - 1):+.1f} %)", True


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
    baseline, frame, wrapper, eyespace = {}, {}, {}, {}
    for parts, b in rows:
        if parts[0] in ("depth", "color"):
            layer, inp, setting, direction, entropy, threads = parts
            codec[(layer, inp, setting)][(direction, entropy, threads.split(":")[1])] = b
        elif parts[0] == "baseline":
            baseline[(parts[1], "|".join(parts[2:]))] = b
        elif parts[0] == "frame":
            frame[(parts[1], parts[2], parts[4].split(":")[1])] = b
        elif parts[0] == "wrapper":
            wrapper[(parts[1], parts[2], parts[3])] = b
        elif parts[0] == "eyespace":
            eyespace[tuple(parts[1:])] = b

    inputs = sorted({k[1] for k in codec}, key=lambda n: rank(INPUT_ORDER, n))
    codec = dict(sorted(codec.items(), key=lambda kv: (kv[0][0], rank(INPUT_ORDER, kv[0][1]),
                                                       rank(DEPTH_ORDER if kv[0][0] == "depth" else COLOR_ORDER, kv[0][2]))))
    baseline = dict(sorted(baseline.items(), key=lambda kv: (rank(INPUT_ORDER, kv[0][0]), kv[0][1])))
    frame = dict(sorted(frame.items(), key=lambda kv: (rank(INPUT_ORDER, kv[0][0]), kv[0][2])))
    wrapper = dict(sorted(wrapper.items(), key=lambda kv: (rank(INPUT_ORDER, kv[0][0]), kv[0][1], kv[0][2])))
    eyespace = dict(sorted(eyespace.items(), key=lambda kv: (kv[0][1], float(kv[0][2]), rank(DEPTH_ORDER, kv[0][3]))))
    out = []
    w = out.append
    w(f"Command: `{args.command}` (runs `build/bin/codec_bench`, then `bench/report_codecs.py`). "
      f"Machine: {context.get('num_cpus')} × {context.get('mhz_per_cpu')} MHz, run {context.get('date', '')[:16]}; "
      f"depth kernels (U24, QUANT24, QUANT16): {context.get('depth_kernel', '?')}; frames {context.get('frame', '?')}. "
      "Rates are MPix/s of the whole frame, tile by tile, the median of the run's repetitions; `1t` one thread, `all` every core. "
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
    w("#### Our stages against the libraries they wrap (same tiles, one thread)")
    w("")
    w("Each row is one benchmark that alternates ours and the library every iteration, "
      "repeated 7 times interleaved with the rest of the run; `ours / library` is the speed ratio, min / median / max over the "
      "repetitions. Judged two-sided on the median: slower than −10 % is a failure; faster than the library it calls is "
      "reported as parity, since a wrapper cannot beat it — the difference is the machine's noise.")
    w("")
    w("| input | stage | direction | ours MPix/s | library MPix/s | ours / library min / median / max | verdict |")
    w("|---|---|---|---|---|---|---|")
    wrapper_ok = True
    for (inp, stage, direction), b in wrapper.items():
        lo = b["spread"].get("min", {}).get("ours_vs_library")
        hi = b["spread"].get("max", {}).get("ours_vs_library")
        verdict, ok = wrapper_verdict(b["ours_vs_library"])
        wrapper_ok &= ok
        w(f"| {inp} | {stage} | {direction} | {fmt(b['ours_MPix/s'])} | {fmt(b['library_MPix/s'])} | "
          f"{fmt(lo, 3) if lo else '–'} / {b['ours_vs_library']:.3f} / {fmt(hi, 3) if hi else '–'} | {verdict} |")
    w("")
    w("#### Whole frame: 1440×1440 RGB-D, JPEG q90 4:4:4 + QUANT24+LZ4 (FrameEncoder, BACKGROUND allowed)")
    w("")
    w("| input | threads | ms / frame | MPix/s | bytes / frame | background tiles |")
    w("|---|---|---|---|---|---|")
    for (inp, setting, threads), b in frame.items():
        w(f"| {inp} | {threads} | {b['real_time']:.2f} | {fmt(b['MPix/s'])} | {int(b['frame_bytes'])} | {int(b['background_tiles'])} |")
    w("")
    if eyespace:
        eye_input = next(iter(eyespace))[0]
        w(f"#### Depth error in eye space ({eye_input}, rendered again for each convention and far/near ratio)")
        w("")
        w("Window depth unprojected with the view's near and far to eye-space depth (distance along the view axis, in the mesh's "
          "units, metres; far = 4 bounding radii, near = far / ratio), in double, surface pixels of the original only. "
          "Standard: NDC z ∈ [−1, 1], near → 0; reversed: NDC z ∈ [0, 1], near → 1, far → 0. Lossy depth codecs only. "
          "A background flip unprojects to the far plane, which dominates a zfp row's maximum. The reference is the "
          "renderer's own float window depth, not the exact hit distance: in standard depth at a large ratio that float is "
          "itself no finer than U24's levels (U24 reads as lossless there), so standard rows understate what is lost "
          "against reversed ones. The integer codecs treat both conventions alike (their levels are uniform in window depth).")
        w("")
        w("| convention | far/near | codec | window PSNR dB | max \\|Δz\\| | RMS Δz | max \\|Δz\\|/z | RMS Δz/z | bg flips |")
        w("|---|---|---|---|---|---|---|---|---|")
        for (inp, convention, ratio, setting), b in eyespace.items():
            w(f"| {convention} | {float(ratio):.0e} | {setting} | {fmt_psnr(b['psnr_db'])} | {sci(b['eye_max_abs'])} | {sci(b['eye_rms_abs'])} | "
              f"{sci(b['eye_max_rel'])} | {sci(b['eye_rms_rel'])} | {int(b['background_flips'])} |")
        w("")

    # Targets: rates on the surface-filled input (the other motorbike view beside them for comparison).
    target_input = TARGET_INPUT if TARGET_INPUT in inputs else next((i for i in inputs if i.startswith("motorbike")), "sphere")
    other = "motorbike" if target_input != "motorbike" and "motorbike" in inputs else None
    checks = []
    for setting, direction, target in RATE_TARGETS:
        got = codec.get(("depth", target_input, setting), {}).get((direction, "none", "1"), {}).get("MPix/s")
        beside = codec.get(("depth", other, setting), {}).get((direction, "none", "1"), {}).get("MPix/s") if other else None
        if got:
            note = f" ({other}: {beside:.0f})" if beside else ""
            checks.append((f"{setting} {'compress' if direction == 'encode' else 'decompress'}, one core, {target_input}",
                           f"≥ {target:.0f} MPix/s", f"{got:.0f} MPix/s{note}", got >= target))
    for (inp, stage, direction), b in wrapper.items():
        if inp == target_input:
            verdict, ok = wrapper_verdict(b["ours_vs_library"])
            checks.append((f"{stage} {direction}, {inp}", "within 10 %, two-sided", f"median {b['ours_vs_library']:.3f}: {verdict}", ok))
    # The frame target is judged on the hard input, the close-up full of geometry (no background tile to
    # leave out); the overview's two-thirds background beside it.
    f = frame.get((target_input, "JPEG q90 4:4:4 + QUANT24+LZ4", "all"))
    easy = frame.get(("motorbike", "JPEG q90 4:4:4 + QUANT24+LZ4", "all"))
    if f:
        beside = f" (motorbike, 66 % background: {easy['real_time']:.2f} ms)" if easy else ""
        checks.append((f"1440² frame encode, all cores, {target_input}", f"< {FRAME_MS:.0f} ms", f"{f['real_time']:.2f} ms{beside}",
                       f["real_time"] < FRAME_MS))
    w(f"#### Targets (rates on {target_input})")
    w("")
    w("| what | target | measured | |")
    w("|---|---|---|---|")
    for what, target, got, ok in checks:
        w(f"| {what} | {target} | {got} | {'met' if ok else '**missed**'} |")
    if not wrapper_ok:
        w("")
        w("Some stage is slower than the library it wraps by more than 10 % on another input: see the table above.")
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

    plot(codec, args.plot, target_input)

    replace_section(args.results, "codec_bench", "Codecs (`bench/codec_bench`)", section, sources=[args.json])
    print(section)
    print(f"\nwrote {args.results} and {args.plot}")
    return 0 if all(ok for *_, ok in checks) and wrapper_ok else 1


def plot(codec, path, shown):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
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
