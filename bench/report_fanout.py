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
    lines = [f"Command: `{a.command}` (runs `mpirun -np N+1 build/bin/fanout_bench` for each N, then `bench/report_fanout.py`). "
             f"RGBA8 tiles of {runs[0]['tile_bytes'] // 1024} KiB, {runs[0]['frames']} frames of {runs[0]['tiles_per_frame']} tiles, "
             f"each tile to one node; raw MPI sends the same messages with MPI_Isend in the same run. Median (min–max) of "
             f"{runs[0]['repetitions']} interleaved repetitions. Latency: tile handed to the fan-out → the node has it, tiles fed as "
             "a 1 Gbit/s link delivers them. On this 2-core machine every N > 1 is oversubscribed (N + 1 ranks, plus the gateway's "
             "feeding thread), so those rows show contention as much as the fan-out.",
             "",
             "| nodes | raw MPI MB/s | fan-out MB/s | fan-out tiles/s | fan-out / raw | latency p50 ms | latency p99 ms | frames dropped |",
             "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        lines.append(f"| {r['nodes']} | {cell(r['raw_mpi_mb_per_s'])} | {cell(r['fanout_mb_per_s'])} | {cell(r['fanout_tiles_per_s'])} | "
                     f"{cell(r['ratio_to_raw'], 2)} | {cell(r['latency_p50_ms'], 2)} | {cell(r['latency_p99_ms'], 2)} | {r['frames_dropped']} |")
    target = runs[0]
    ok_ratio = target["ratio_to_raw"]["median"] >= 0.8
    ok_latency = target["latency_p99_ms"]["median"] < 2.0
    lines += ["",
              f"Targets (gateway + 1 node, not oversubscribed): fan-out ≥ 80 % of raw MPI — **{'met' if ok_ratio else 'not met'}** "
              f"({target['ratio_to_raw']['median']:.0%}); added latency p99 < 2 ms — **{'met' if ok_latency else 'not met'}** "
              f"({target['latency_p99_ms']['median']:.2f} ms)."]
    replace_section(a.results, "fanout_bench", "Fan-out over MPI (`bench/fanout_bench`)", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
