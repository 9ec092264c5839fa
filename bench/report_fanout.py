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


def huge(run):
    return run.get("huge_pages") in ("always", "malloc")


def pages(run):
    return "huge" if huge(run) else {"none": "4 KiB"}.get(run.get("huge_pages"), "–")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("files", nargs="+")
    p.add_argument("--command", default="./run bench")
    p.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "RESULTS.md"))
    a = p.parse_args()
    # Huge pages first at each node count: they are how hrr-launch runs the job, and the targets' runs.
    runs = sorted((json.load(open(f)) for f in a.files), key=lambda r: (r["nodes"], not huge(r)))
    first = runs[0]
    small = next((r for r in runs if r["nodes"] == first["nodes"] and r.get("huge_pages") == "none"), None)
    kept, seen = [], set()
    for r in runs:
        if (r["nodes"], pages(r)) in seen:
            print(f"note: two runs into {r['nodes']} node(s) on {pages(r)} pages (THP `always` gives huge pages unasked); "
                  "the second is left out", file=sys.stderr)
            continue
        seen.add((r["nodes"], pages(r)))
        kept.append(r)
    runs = kept
    lines = [f"Command: `{a.command}` (runs `mpirun -np N+1 build/bin/fanout_bench` for each N, then `bench/report_fanout.py`). "
             f"Input `{first['input']}`: a {first['view']}² view in 256² tiles, {first['tiles_per_frame']} tiles a frame "
             f"(colour and depth), {first['frames']} frames; the tiles of a tile position go to node (position mod N), as the "
             "`screens` layout routes whole views. Forward: the link's encoded tiles (JPEG q90 4:4:4, QUANT24 + LZ4), as the link "
             "hands them over. Decode: the gateway decodes each frame on its thread pool and sends raw RGBA8 + f32, decoding "
             "included in the time. Raw MPI sends one message of each tile's size (its cluster framing included) with MPI_Isend, "
             "8 in flight a node, in the same run, from one buffer that stays in cache and in the TLB; \"raw from tiles\" sends each "
             "tile's message from the tile's own bytes, its head in the room before its data (every frame's tiles a copy of their "
             "own), and the node receives it into a buffer of its own, its size found by a probe: the fan-out's pattern, raw, the "
             "least a fan-out of these tiles does; \"/ from tiles\" is the forward fan-out against it. \"forward, fed ahead\": "
             "the fan-out from queues filled before its clock starts, as raw MPI's data are there before its clock starts, so "
             "that only the fan-out's MPI thread and the nodes share the cores. Median (min–max) of {first['repetitions']} interleaved repetitions. Latency: "
             "forward mode fed as a 1 Gbit/s link delivers the tiles, tile handed to the fan-out → the node has it. On this "
             "2-core machine the gateway's feeding thread (the link's stand-in) shares the cores with its MPI thread and the "
             "nodes, and every N > 1 is oversubscribed. Pages: every rank's malloc on transparent huge pages (`huge`: "
             "GLIBC_TUNABLES=glibc.malloc.hugetlb=1, as hrr-launch runs the job) or on 4 KiB pages; the baselines of a row ran "
             "on the same pages as its fan-out.",
             "",
             "| nodes | pages | mode | raw MPI MB/s | raw from tiles MB/s | fan-out MB/s | fan-out tiles/s | fan-out / raw | / from tiles | frames dropped |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        for mode in ("forward", "forward_fed_ahead", "decode"):
            m = r.get(mode)
            if not m:
                continue
            from_tiles = r.get("raw_mpi_from_tiles_mb_per_s") if mode == "forward" else None
            against = r.get("forward_ratio_to_raw_from_tiles") if mode == "forward" else None
            lines.append(f"| {r['nodes']} | {pages(r)} | {mode.replace('_', ' ').replace('forward ', 'forward, ')} | {cell(m['raw_mpi_mb_per_s'])} | {cell(from_tiles) if from_tiles else '–'} | "
                         f"{cell(m['fanout_mb_per_s'])} | {cell(m['fanout_tiles_per_s'])} | {cell(m['ratio_to_raw'], 2)} | "
                         f"{cell(against, 2) if against else '–'} | {m['frames_dropped']} |")
    lines += ["", "| nodes | pages | added latency p50 ms | p99 ms |", "|---|---|---|---|"]
    for r in runs:
        if r.get("latency_p50_ms") and r.get("latency_p99_ms"):  # null: run with --latency 0
            lines.append(f"| {r['nodes']} | {pages(r)} | {cell(r['latency_p50_ms'], 3)} | {cell(r['latency_p99_ms'], 3)} |")
    steps = first.get("raw_mpi_steps_mb_per_s")
    if steps:  # --steps 1: raw MPI from its best case to what the fan-out does, each step alone
        names = {"one_buffer": "one buffer (the target's baseline)",
                 "from_tiles_into_one_buffer": "from the tiles' own bytes (2 MB of distinct memory a frame), as the fan-out sends "
                                               "them, into one buffer",
                 "from_tiles_into_fresh_buffers": "… into a buffer allocated for each",
                 "from_tiles_probed": "… its size found by a probe, as a node must: the fan-out's pattern, raw (the least a "
                                      "fan-out of these tiles does)"}
        # Two of the steps are the baselines, measured once, in the same repetitions; the rows in `names`' order.
        measured = {**steps, "one_buffer": first["forward"]["raw_mpi_mb_per_s"], "from_tiles_probed": first.get("raw_mpi_from_tiles_mb_per_s")}
        steps = {key: measured[key] for key in names if measured.get(key)}
        best = steps["one_buffer"]["median"]
        lines += ["", f"Where the gap goes ({first['nodes']} node, {pages(first)} pages): raw MPI a step at a time from the target's "
                  "baseline to what the fan-out does, each measured alone in the same run.", "",
                  "| raw MPI | MB/s | of one buffer |", "|---|---|---|"]
        for key, t in steps.items():
            lines.append(f"| {names.get(key, key)} | {cell(t)} | {t['median'] / best:.2f} |")
        if first.get("forward_fed_ahead"):
            f = first["forward_fed_ahead"]["fanout_mb_per_s"]
            lines.append(f"| the fan-out, fed ahead | {cell(f)} | {f['median'] / best:.2f} |")
        f = first["forward"]["fanout_mb_per_s"]
        lines.append(f"| the fan-out itself | {cell(f)} | {f['median'] / best:.2f} |")
    ratio = first["forward"]["ratio_to_raw"]["median"]
    ahead = (first.get("forward_fed_ahead") or {}).get("ratio_to_raw", {}).get("median")
    from_tiles = (first.get("forward_ratio_to_raw_from_tiles") or {}).get("median")
    latency = (first.get("latency_p99_ms") or {}).get("median")
    verdict = lambda ok: "met" if ok else "not met"  # noqa: E731
    lines += ["",
              f"Targets (gateway + 1 node, not oversubscribed, {pages(first)} pages): forward fan-out ≥ 80 % of raw MPI — "
              f"**{verdict(ratio >= 0.8)}** ({ratio:.2f} of raw MPI as measured since the target was set, from one buffer"
              + (f"; {small['forward']['ratio_to_raw']['median']:.2f} on 4 KiB pages, "
                 f"{small['forward']['fanout_mb_per_s']['median']:.0f} against {first['forward']['fanout_mb_per_s']['median']:.0f} MB/s"
                 if small and small is not first else "") + ")"
              + (f"; fed ahead {ahead:.2f}" if ahead is not None else "")
              + (f"; for comparison, not the target's measure: {from_tiles:.2f} of raw MPI in the fan-out's own pattern, from "
                 "the tiles' own bytes" if from_tiles is not None else "")
              + "; added latency p99 < 2 ms — "
              + (f"**{verdict(latency < 2.0)}** ({latency:.2f} ms)." if latency is not None else "not measured.")]
    replace_section(a.results, "fanout_bench", "Fan-out over MPI (`bench/fanout_bench`)", "\n".join(lines), sources=a.files)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
