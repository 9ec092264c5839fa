#!/usr/bin/env python3
"""Turns render_bench's Google Benchmark JSON into the render-server table of
bench/RESULTS.md (frames/s and MPix/s of render, encode and the whole frame path).

usage: report_render.py RESULTS_JSON [--results bench/RESULTS.md] [--command "./run bench"]
"""
import argparse
import json
import os
import re

from results_md import replace_section

ap = argparse.ArgumentParser()
ap.add_argument("json")
ap.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "RESULTS.md"))
ap.add_argument("--command", default="./run bench")
args = ap.parse_args()
data = json.load(open(args.json))
ctx = data["context"]
rows = []
for b in data["benchmarks"]:
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    name = re.sub(r"/(min_time:[0-9.]+/)?real_time(_median)?$", "", b.get("run_name", b["name"]))
    stage, scene, what = (name.split("|") + ["", ""])[:3]
    rows.append((stage, scene, what, b))

out = [f"Command: `{args.command}` (runs `build/bin/render_bench`, then `bench/report_render.py`). "
       f"Machine: {ctx.get('num_cpus')} × {ctx.get('mhz_per_cpu')} MHz; scene: {ctx.get('scene', '?')}.", "",
       "| stage | view | what | ms / frame | frames/s | MPix/s | latency ms | render ms | encode ms | bytes / frame |",
       "|---|---|---|---|---|---|---|---|---|---|"]
for stage, scene, what, b in rows:
    def c(key, fmt="{:.1f}"):
        return fmt.format(b[key]) if key in b else "–"
    out.append(f"| {stage} | {scene} | {what} | {b['real_time']:.2f} | {c('frames/s')} | {c('MPix/s')} | {c('latency_ms')} | "
               f"{c('render_ms')} | {c('encode_ms')} | {c('bytes/frame', '{:.0f}')} |")
out.append("")
out.append("Target (from 001_ §5.2.4): at least the 7–11 updates/s that CRESTA reached with 16 nodes of 8 cores, "
           "here on 2 cores with encoding overlapped with rendering.")
section = "\n".join(out)
replace_section(args.results, "render_bench", "Render server (`bench/render_bench`)", section, sources=[args.json])
print(section)
