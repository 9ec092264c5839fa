#!/usr/bin/env python3
"""How evenly the display nodes swap while remote frames arrive and are decoded: the render server (all
cores), the gateway and N display nodes by `hrr-launch --local`, big screens side by side on a front wall,
a head orbiting (every tile changes, every frame decodes whole). From each node's swap log (CONFIG.md §5):
the intervals between its last swaps, p50/p95/max, beside its local rate and late swaps, and the remote
rate. A node that waited for a frame to decode before its next tick shows as a long interval.

usage: swap_jitter.py BIN_DIR [--nodes 2] [--size 1200] [--rate 30] [--seconds 8] [--repetitions 2]
Prints one JSON object a repetition."""
import argparse
import csv
import json
import os
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "tests", "support"))
from cluster_job import ClusterJob, front_wall, write_config  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402


def intervals_ms(work, rank, last):
    with open(os.path.join(work, f"swaps-{rank}.csv")) as f:
        presented = [int(r["presented_ns"]) for r in csv.DictReader(f)][-last:]
    return sorted((b - a) / 1e6 for a, b in zip(presented, presented[1:]))


def run(bin_dir, nodes, size, rate, seconds):
    work = tempfile.mkdtemp(prefix="hrr-jitter-")
    server, port = start_render_server(os.path.join(bin_dir, "hrr-render-server"), threads=None)
    job = None
    try:
        config = {
            "version": 1,
            "remote": {"role": "connect", "address": f"127.0.0.1:{port}"},
            "views": {"layout": "screens"},
            "scene": {"to_room": [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1]},
            "tracking": {"source": "scripted", "head": [0, 1.2, 0.3], "script": {"path": "orbit", "period_s": 4, "radius_m": 0.3}},
            "display": {"rate_hz": rate, "reprojection": "points", "swap_log": "swaps-{rank}.csv"},
            **front_wall(nodes, size),
            "status": {"listen": "127.0.0.1:0"},
        }
        job = ClusterJob(os.path.join(bin_dir, "hrr-launch"), write_config(work, config), work)
        job.wait_until(lambda s: s["frames"]["complete"] >= 3, 60, "three remote frames")
        a, ta = job.status(), time.monotonic()
        time.sleep(seconds)
        b, tb = job.status(), time.monotonic()
    finally:
        if job:
            job.stop()
        stop_process(server)
    swaps = int(seconds * rate)
    result = {"nodes": nodes, "size": size, "rate_hz": rate, "seconds": seconds,
              "remote_hz": (b["frames"]["complete"] - a["frames"]["complete"]) / (tb - ta), "per_node": []}
    for n_a, n_b in zip(a["nodes"], b["nodes"]):
        iv = intervals_ms(work, n_b["rank"], swaps)
        result["per_node"].append({"rank": n_b["rank"], "local_fps": n_b["local_fps"], "late_swaps": (n_b["late_swaps"] or 0) - (n_a["late_swaps"] or 0),
                                   "interval_ms": {"p50": iv[len(iv) // 2], "p95": iv[int(len(iv) * 0.95)], "max": iv[-1]}})
    return result


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("bin_dir")
    p.add_argument("--nodes", type=int, default=2, choices=(1, 2, 3))
    p.add_argument("--size", type=int, default=1200)
    p.add_argument("--rate", type=int, default=30)
    p.add_argument("--seconds", type=float, default=8)
    p.add_argument("--repetitions", type=int, default=2)
    a = p.parse_args()
    a.bin_dir = os.path.abspath(a.bin_dir)  # the job runs in a directory of its own
    if not 64 <= a.size <= 4096 or not 1 <= a.rate <= 240 or not 1 <= a.seconds <= 600 or not 1 <= a.repetitions <= 50:
        p.error("--size 64..4096, --rate 1..240, --seconds 1..600, --repetitions 1..50")
    for _ in range(a.repetitions):
        print(json.dumps(run(a.bin_dir, a.nodes, a.size, a.rate, a.seconds)), flush=True)


if __name__ == "__main__":
    main()
