#!/usr/bin/env python3
"""The fan-out benchmark's table for bench/RESULTS.md, from the JSON files that
fanout_bench wrote for each node count (bench/results/fanout_N.json)."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from results_md import replace_section  # noqa: E402


def cell(t, digits=0):
    return f"{t['median']:.{digits}f} ({t['min']:.{digits}f}–{t['max']:.{digits}f})"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("files", nargs="+")
    p.add_argument("--command", default="./run bench")
    p.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "RESULTS.md"))
    a = p.parse_args()
    runs = sorted((json.load(open(f)) for f in a.files), key=lambda r: r["nodes"])
    first = runs[0]
    lines = [f"Command: `{a.command}` (runs `mpirun -np N+1 build/bin/fanout_bench` for each N, then `bench/report_fanout.py`). "
             f"Input `{first['input']}`: a {first['view']}² view in 256² tiles, {first['tiles_per_frame']} tiles a frame "
             f"(colour and depth), {first['frames']} frames; the tiles of a tile position go to node (position mod N), as the "
             "`screens` layout routes whole views. Forward: the link's encoded tiles (JPEG q90 4:4:4, QUANT24 + LZ4), as the link "
             "hands them over. Decode: the gateway decodes each frame on its thread pool and sends raw RGBA8 + f32, decoding "
             "included in the time. Raw MPI sends one message of each tile's size (its cluster framing included) with MPI_Isend, "
             f"8 in flight a node, in the same run. Median (min–max) of {first['repetitions']} interleaved repetitions. Latency: "
             "forward mode fed as a 1 Gbit/s link delivers the tiles, tile handed to the fan-out → the node has it. On this "
             "2-core machine the gateway's feeding thread (the link's stand-in) shares the cores with its MPI thread and the "
             "nodes, and every N > 1 is oversubscribed.",
             "",
             "| nodes | mode | raw MPI MB/s | fan-out MB/s | fan-out tiles/s | fan-out / raw | frames dropped |",
             "|---|---|---|---|---|---|---|"]
    for r in runs:
        for mode in ("forward", "decode"):
            m = r.get(mode)
            if not m:
                continue
            lines.append(f"| {r['nodes']} | {mode} | {cell(m['raw_mpi_mb_per_s'])} | {cell(m['fanout_mb_per_s'])} | "
                         f"{cell(m['fanout_tiles_per_s'])} | {cell(m['ratio_to_raw'], 2)} | {m['frames_dropped']} |")
    lines += ["", "| nodes | added latency p50 ms | p99 ms |", "|---|---|---|"]
    for r in runs:
        lines.append(f"| {r['nodes']} | {cell(r['latency_p50_ms'], 3)} | {cell(r['latency_p99_ms'], 3)} |")
    ok_ratio = first["forward"]["ratio_to_raw"]["median"] >= 0.8
    ok_latency = first["latency_p99_ms"]["median"] < 2.0
    lines += ["",
              f"Targets (gateway + 1 node, not oversubscribed): forward fan-out ≥ 80 % of raw MPI — **{'met' if ok_ratio else 'not met'}** "
              f"({first['forward']['ratio_to_raw']['median']:.0%}); added latency p99 < 2 ms — **{'met' if ok_latency else 'not met'}** "
              f"({first['latency_p99_ms']['median']:.2f} ms)."]
    replace_section(a.results, "fanout_bench", "Fan-out over MPI (`bench/fanout_bench`)", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
