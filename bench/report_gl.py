#!/usr/bin/env python3
"""gl_reproject_bench's table for bench/RESULTS.md."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from results_md import replace_section  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("file")
    p.add_argument("--command", default="./build/bin/gl_reproject_bench --repetitions 10")
    p.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "RESULTS.md"))
    a = p.parse_args()
    r = json.load(open(a.file))
    u = r["upload_ms"]
    lines = [f"Command: `{a.command}`, then `bench/report_gl.py`. Renderer: {r['renderer']}. Input: {r['input']}, "
             f"{r['size']}² an eye; {r['repetitions']} repetitions, each interleaved with the CPU reference's (`cpu_ms`, this machine's "
             "2 cores). An eye on the GPU is what a node with `display.backend: gl` spends on it at each tick: drawn from the frame's "
             "textures, its colour and depth read back (waiting for the GPU). Differing: pixels more than 2 levels or 1e-5 of the depth "
             "from the CPU's image.",
             "",
             f"Upload of a frame's view, once for all its eyes and ticks (colour RGBA8 and depth R32F, {r['size']}², "
             f"{r['size'] ** 2 * 8 / 1e6:.1f} MB, copied into a mapped pixel buffer on the pool, then into the texture array, waiting for the GPU): "
             f"{u['p50']:.2f} ms p50, {u['p99']:.2f} ms p99 ({r['upload_mb_per_s']:.0f} MB/s).",
             "",
             "| method | GPU ms p50 | p99 | min–max | CPU ms p50 | pixels differing |",
             "|---|---|---|---|---|---|"]
    for m in r["methods"]:
        g, c = m["gpu_ms"], m["cpu_ms"]
        lines.append(f"| {m['method']} | {g['p50']:.1f} | {g['p99']:.1f} | {g['min']:.1f}–{g['max']:.1f} | {c['p50']:.1f} | "
                     f"{m['pixels_differing']} of {m['pixels']} ({100 * m['pixels_differing'] / m['pixels']:.2f} %) |")
    n = r.get("new_frame_first_tick")
    if n:
        t, h, w = n["uploaded_at_the_tick_ms"], n["uploaded_ahead_ms"], n["upload_ahead_ms"]
        lines += ["",
                  f"The first tick of a new frame as a node draws it ({n['method']}, one eye): its view uploaded at that tick "
                  f"{t['p50']:.1f} ms p50, {t['p99']:.1f} ms p99 ({t['min']:.1f}–{t['max']:.1f}); uploaded ahead on the upload thread as the "
                  f"frame completed {h['p50']:.1f} ms p50, {h['p99']:.1f} ms p99 ({h['min']:.1f}–{h['max']:.1f}), the upload ahead taking "
                  f"{w['p50']:.1f} ms p50 ({w['min']:.1f}–{w['max']:.1f}) off the frame loop ({n['frames_uploaded_ahead']} frames)."]
    replace_section(a.results, "gl_reproject_bench", "Reprojection on the GPU (`bench/gl_reproject_bench`)", "\n".join(lines), sources=[a.file])
    print("\n".join(lines))


if __name__ == "__main__":
    main()
