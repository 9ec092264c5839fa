#!/usr/bin/env python3
"""remote.requests_in_flight over a long link (issue 28): the e2e job of run_e2e.py (render server on all cores
behind hrr-link-relay, the demo's 4-wall CAVE, timesteps playing at 30 fps) with the head orbiting, so every
frame is new, over link b (10 MB/s, 200 ms RTT) and c (50 Mbit/s, 30 ms RTT), with QUANT24+Zstd depth and
JPEG colour, for a fixed number of requests in flight and for "auto". Each setting `--repetitions` times, a
fresh job each: remote frames/s and request→frame latency p50, min/median/max, and the bound "auto" settled
on. One JSON object on stdout.

usage: in_flight.py BIN_DIR [--links b,c] [--settings 1,2,4,8,auto] [--repetitions 3] [--seconds 8]"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
from run_e2e import LINKS, measure  # noqa: E402
from results_md import run_identity  # noqa: E402

CHAIN = "Quant+Zstd/JPEG"


def spread(values):
    return {"min": min(values), "median": statistics.median(values), "max": max(values)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("bin_dir")
    parser.add_argument("--links", default="b,c")
    parser.add_argument("--settings", default="1,2,4,8,auto")
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=8)
    parser.add_argument("--warmup", type=float, default=3)
    args = parser.parse_args()
    rows = []
    for link in args.links.split(","):
        for setting in args.settings.split(","):
            in_flight = setting if setting == "auto" else int(setting)
            runs = [measure(os.path.abspath(args.bin_dir), link, "screens", CHAIN, "moving", args.seconds, args.warmup, in_flight)
                    for _ in range(args.repetitions)]
            row = {"link": link, "link_name": LINKS[link]["name"], "requests_in_flight": setting, "chain": CHAIN,
                   "remote_hz": spread([r["remote_hz"] for r in runs]), "latency_p50_s": spread([r["latency_s"] for r in runs]),
                   "latency_p95_s": spread([r["latency_p95_s"] for r in runs]), "mb_per_s": spread([r["mb_per_s"] for r in runs]),
                   "local_hz": spread([r["local_hz"] for r in runs]), "in_flight_limit": [r["in_flight_limit"] for r in runs]}
            print(f"in_flight: {row['link_name']}, {setting}: remote {row['remote_hz']['median']:.1f} Hz, "
                  f"latency p50 {row['latency_p50_s']['median']:.3f} s, bound {row['in_flight_limit']}", file=sys.stderr, flush=True)
            rows.append(row)
    print(json.dumps({"identity": run_identity(), "repetitions": args.repetitions, "seconds": args.seconds, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
