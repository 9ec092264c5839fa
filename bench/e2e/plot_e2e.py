#!/usr/bin/env python3
"""Plots of bench/results/e2e.json: per row, bandwidth and remote frame rate, and the coded sizes of
depth and colour against the seeds' (000_... Table 2). usage: plot_e2e.py E2E.json OUT.png"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from run_e2e import LINKS, SEEDS, chain_text, key_of, rows_of  # noqa: E402

order = {}
for row in rows_of("table2", list(LINKS)) + rows_of("all", list(LINKS)):
    order.setdefault(row, len(order))
results = sorted(json.load(open(sys.argv[1])), key=lambda r: order.get(key_of(r), len(order)))
labels = [f"{LINKS[r['link']]['name']}, {r.get('head', 'still')} head\n{r['layout']}, {chain_text(r)}" for r in results]
x = range(len(results))
fig, (top, bottom) = plt.subplots(2, 1, figsize=(max(8, len(results) * 0.45), 9), sharex=True)
top.bar([i - 0.2 for i in x], [r["mb_per_s"] for r in results], 0.4, label="link MB/s")
top.bar([i + 0.2 for i in x], [r["remote_hz"] for r in results], 0.4, label="remote frames/s")
top.plot(list(x), [r["local_hz"] for r in results], "k.-", label="local frames/s (slowest node)")
top.set_title("End to end on this machine (0.92 MPix CAVE behind hrr-link-relay; still and moving head; codecs.auto rows)")
top.set_yscale("log")
top.legend(fontsize=8)
for key, offset, name in (("depth_pct", -0.2, "depth"), ("rgb_pct", 0.2, "RGB")):
    bottom.bar([i + offset for i in x], [r[key] for r in results], 0.4, label=f"{name} % of raw (ours)")
    seeds = [SEEDS.get((r["layout"], r["chain"])) if r["link"] == "a" and r.get("head", "still") == "still" else None for r in results]
    bottom.plot([i + offset for i, s in zip(x, seeds) if s], [s[4 if name == "depth" else 5] for s in seeds if s], "x", markersize=8,
                label=f"{name} % (seeds, Table 2)")
bottom.set_yscale("log")
bottom.set_ylabel("coded size, % of raw (log)")
bottom.legend(fontsize=8)
bottom.set_xticks(list(x))
bottom.set_xticklabels(labels, rotation=75, ha="right", fontsize=6)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
print(sys.argv[2])
