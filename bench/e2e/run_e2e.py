#!/usr/bin/env python3
"""The seeds' Table 2 (000_..., section 4) on this machine: the render server behind hrr-link-relay
(an emulated link), the gateway and the demo's 4-wall CAVE (config/demo-cave.json) by hrr-launch
--local, the remote stepping through the motorbike's timesteps as fast as it can (scene.play_fps,
as the seeds measured with timesteps advancing and no interaction). For each row (link, layout,
depth codec, colour codec): local frame rate, link bandwidth, added latency (request -> frame
complete, p50), remote frame rate, and the coded size of depth and colour relative to raw.

Rows are measured one after the other, each for --seconds after a warm-up; results go to a JSON file
row by row, and a run skips the rows it finds there (resumable; --fresh starts over). Then a
Markdown table, with the seeds' rows beside ours, goes to bench/results/e2e.md.

Beyond the seeds: rows with the head moving (scripted orbit: every tile changes, the hard input),
and rows with `codecs.auto` choosing the chain and scale, beside the best fixed chain of their link.

usage: run_e2e.py BIN_DIR [--links a,b,c] [--rows table2|quick|all] [--seconds S] [--out DIR] [--fresh (these links again)]
links: a = 1 Gbit/s LAN (no added delay), b = 10 MB/s with 200 ms RTT (the seeds' SC demo),
       c = 50 Mbit/s with 30 ms RTT"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
from cluster_job import ClusterJob  # noqa: E402
sys.path.insert(0, os.path.join(ROOT, "bench"))
from results_md import run_identity  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402

LINKS = {"a": {"name": "1 Gbit/s LAN", "rate_mbit": 1000, "delay_ms": 0},
         "b": {"name": "10 MB/s, 200 ms RTT", "rate_mbit": 80, "delay_ms": 100},
         "c": {"name": "50 Mbit/s, 30 ms RTT", "rate_mbit": 50, "delay_ms": 15}}
# Table 2's codec chains, as depth / colour (000_... names), and ours for each.
CHAINS = {
    "raw/raw": {"depth": "f32", "depth_entropy": "none", "color": "rgba8", "color_entropy": "none"},
    "LZ4/LZ4": {"depth": "f32", "depth_entropy": "lz4", "color": "rgba8", "color_entropy": "lz4"},
    "Zstd/Zstd": {"depth": "f32", "depth_entropy": "zstd", "color": "rgba8", "color_entropy": "zstd"},
    "Zstd/JPEG": {"depth": "f32", "depth_entropy": "zstd", "color": "jpeg", "color_entropy": "none"},
    "zfp/Zstd": {"depth": "zfp", "depth_entropy": "none", "color": "rgba8", "color_entropy": "zstd"},
    "zfp+Zstd/Zstd": {"depth": "zfp", "depth_entropy": "zstd", "color": "rgba8", "color_entropy": "zstd"},
    "Quant/Zstd": {"depth": "quant24", "depth_entropy": "none", "color": "rgba8", "color_entropy": "zstd"},
    "Quant+LZ4/LZ4": {"depth": "quant24", "depth_entropy": "lz4", "color": "rgba8", "color_entropy": "lz4"},
    "Quant+Zstd/Zstd": {"depth": "quant24", "depth_entropy": "zstd", "color": "rgba8", "color_entropy": "zstd"},
    # Not in Table 2: the smallest chain codecs.auto may choose, for the moving-head rows.
    "Quant+Zstd/JPEG": {"depth": "quant24", "depth_entropy": "zstd", "color": "jpeg", "color_entropy": "none"},
    "auto": {"auto": True},  # codecs.auto: the gateway's choice (gateway/codec_policy.hpp)
}
MOVING_CHAINS = ("raw/raw", "LZ4/LZ4", "Zstd/JPEG", "Quant+Zstd/Zstd", "Quant+Zstd/JPEG", "auto")
# The seeds' Table 2: local Hz, MB/s, added latency s, remote Hz, relative depth %, relative RGB %.
SEEDS = {
    ("screens", "raw/raw"): (60, 110, 2, 0.5, 100.0, 100.0), ("screens", "LZ4/LZ4"): (60, 42, 0.2, 4.0, 8.0, 3.0),
    ("screens", "Zstd/Zstd"): (60, 32, 0.18, 4.3, 6.4, 1.6), ("screens", "Zstd/JPEG"): (60, 35, 0.18, 4.3, 6.4, 2.2),
    ("screens", "zfp/Zstd"): (60, 40, 0.17, 4.3, 8.1, 1.5), ("screens", "zfp+Zstd/Zstd"): (60, 6.7, 0.16, 4.3, 0.3, 1.5),
    ("screens", "Quant/Zstd"): (60, 65, 0.24, 3.3, 18.8, 1.5), ("screens", "Quant+LZ4/LZ4"): (60, 16, 0.16, 4.3, 1.3, 3.0),
    ("screens", "Quant+Zstd/Zstd"): (60, 10, 0.16, 4.3, 1.0, 1.5), ("cubemap5", "Quant+Zstd/Zstd"): (30, 2.9, 0.09, 4.6, 0.5, 0.9),
    ("cubemap1+4/4", "Quant+Zstd/Zstd"): (50, 4.3, 0.07, 7.7, 1.2, 2.3),
}


def rows_of(kind, links):
    """(link, layout, chain, head) for each row of the kind."""
    table2 = [c for c in CHAINS if c not in ("auto", "Quant+Zstd/JPEG")]
    rows = []
    for link in links:
        if kind in ("table2", "all"):
            rows += [(link, "screens", chain, "still") for chain in table2 + ["auto"]]
            rows += [(link, layout, "Quant+Zstd/Zstd", "still") for layout in ("cubemap5", "cubemap1+4/4")]
            rows += [(link, "screens", chain, "moving") for chain in MOVING_CHAINS]
            rows += [(link, "cubemap1+4/4", "Quant+Zstd/Zstd", "moving")]
        if kind == "all":
            rows += [(link, layout, chain, "still") for layout in ("cubemap5", "cubemap1+4/4") for chain in table2 if chain != "Quant+Zstd/Zstd"]
        if kind == "quick":
            rows += [(link, "screens", c, "still") for c in ("raw/raw", "LZ4/LZ4", "Quant+Zstd/Zstd", "auto")]
            rows += [(link, "screens", c, "moving") for c in ("Quant+Zstd/Zstd", "auto")]
            rows += [(link, layout, "Quant+Zstd/Zstd", "still") for layout in ("cubemap5", "cubemap1+4/4")]
    return rows


def key_of(r):
    return (r["link"], r["layout"], r["chain"], r.get("head", "still"))


def pixels(status_screens, layout, face_size):
    if layout == "screens":
        return sum(s["size"][0] * s["size"][1] for s in status_screens)
    return face_size * face_size * {"cubemap6": 6, "cubemap5": 5, "cubemap1+4/4": 2}[layout]


# The scene every row has rendered since the table began (the motorbike before the front wall, as the demo once
# placed it, and no wand flying it), so that rows measured at different commits stay comparable whatever the
# demo does now.
SCENE_TO_ROOM = [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0, -0.6, 1]


def measure(bin_dir, link, layout, chain, head, seconds, warmup, in_flight=None):
    """One row; `in_flight`: remote.requests_in_flight (CONFIG.md's default "auto" when None)."""
    work = tempfile.mkdtemp(prefix="hrr-e2e-")
    server, server_port = start_render_server(os.path.join(bin_dir, "hrr-render-server"), threads=None)
    relay = subprocess.Popen([os.path.join(bin_dir, "hrr-link-relay"), "--listen", "127.0.0.1:0", "--connect", f"127.0.0.1:{server_port}",
                              "--delay-ms", str(LINKS[link]["delay_ms"]), "--rate-mbit", str(LINKS[link]["rate_mbit"]), "--buffer-kib", "2048"],
                             stderr=subprocess.PIPE, text=True)
    job = None
    try:
        match = re.search(r"relay listening on [^ ]*:(\d+)", relay.stderr.readline())
        if not match:
            raise SystemExit("the relay did not start")
        with open(os.path.join(ROOT, "config", "demo-cave.json")) as f:
            config = json.load(f)
        face_size = 480
        config["remote"] = {"role": "connect", "address": f"127.0.0.1:{match.group(1)}"}
        if in_flight is not None:
            config["remote"]["requests_in_flight"] = in_flight
        config["codecs"] = dict(CHAINS[chain], jpeg_quality=90)
        config["views"] = dict(config["views"], layout=layout, face_size=face_size)
        config["scene"] = dict(config["scene"], to_room=SCENE_TO_ROOM, play_fps=30)
        config["interaction"] = {}  # no scripted wand: the demo's flies the scene, and a still row must stay still
        config["tracking"] = ({"source": "static", "head": [0, 1.6, 0.9]} if head == "still" else
                              {"source": "scripted", "head": [0, 1.6, 0.9], "script": {"path": "orbit", "period_s": 8, "radius_m": 0.3}})
        config["status"] = {"listen": "127.0.0.1:0"}
        config["display"].pop("swap_log", None)
        path = os.path.join(work, "cluster.json")
        with open(path, "w") as f:
            json.dump(config, f)
        job = ClusterJob(os.path.join(bin_dir, "hrr-launch"), path, work)
        job.wait_until(lambda s: s["frames"]["complete"] >= 2, 120, "frames")
        time.sleep(warmup)
        a, ta = job.status(), time.monotonic()
        time.sleep(seconds)
        b, tb = job.status(), time.monotonic()
        dt = tb - ta
        # As the seeds give it: the coded bytes of a layer against the whole images' raw bytes (4 bytes a pixel),
        # so that background and unchanged tiles left out count as compression.
        frames = max(1, b["frames"]["complete"] - a["frames"]["complete"])
        whole = frames * pixels(b["screens"], layout, face_size) * 4
        rel = lambda layer: 100.0 * (b["tiles"][layer]["coded_bytes"] - a["tiles"][layer]["coded_bytes"]) / whole
        fps = [n["local_fps"] for n in b["nodes"] if n["local_fps"] is not None]
        chosen = b.get("codecs_auto")
        return {"link": link, "layout": layout, "chain": chain, "head": head, "seconds": dt, "in_flight_limit": b["frames"].get("in_flight_limit"),
                "auto": chosen and {"chain": chosen["chain"], "scale": chosen["scale"], "switches": chosen["switches"], "reason": chosen["reason"]}, "mpix": pixels(b["screens"], layout, face_size) / 1e6,
                "local_hz": min(fps) if fps else 0, "local_hz_max": max(fps) if fps else 0,
                "mb_per_s": (b["link"]["bytes_in"] - a["link"]["bytes_in"]) / dt / 1e6,
                "latency_s": b["latency_ms"]["p50"] / 1000, "latency_p95_s": b["latency_ms"]["p95"] / 1000,
                "remote_hz": (b["frames"]["complete"] - a["frames"]["complete"]) / dt,
                "depth_pct": rel("depth"), "rgb_pct": rel("color"),
                "dropped": sum(n["frames_dropped"] for n in b["nodes"]) - sum(n["frames_dropped"] for n in a["nodes"])}
    finally:
        if job:
            job.stop()
        for p in (relay, server):
            stop_process(p)


def chain_text(r):
    if r["chain"] != "auto":
        return r["chain"]
    a = r.get("auto") or {}
    return f"auto → {a.get('chain', '?')} @ {a.get('scale', 1):.2f}" + (f" ({a['switches']} switches)" if a.get("switches") else "")


def table(results):
    lines = ["| link | head | layout | depth / colour | MPix | local Hz (min of nodes) | MB/s | latency p50 s | remote Hz | depth % | RGB % | seeds: local Hz, MB/s, latency s, remote Hz, depth %, RGB % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        seed = SEEDS.get((r["layout"], r["chain"]))
        seed_text = ", ".join(f"{v:g}" for v in seed) if seed and r["link"] == "a" and r.get("head", "still") == "still" else "–"
        lines.append(f"| {LINKS[r['link']]['name']} | {r.get('head', 'still')} | {r['layout']} | {chain_text(r)} | {r['mpix']:.2f} | {r['local_hz']:.0f} | "
                     f"{r['mb_per_s']:.1f} | {r['latency_s']:.2f} | {r['remote_hz']:.1f} | {r['depth_pct']:.1f} | {r['rgb_pct']:.1f} | {seed_text} |")
    return "\n".join(lines)


def auto_against_fixed(results):
    """For each link and head: codecs.auto's remote rate beside the best fixed chain's (screens layout)."""
    lines = ["| link | head | auto's choice | auto remote Hz | best fixed chain | its remote Hz | auto / best |", "|---|---|---|---|---|---|---|"]
    for link in LINKS:
        for head in ("still", "moving"):
            rows = [r for r in results if r["link"] == link and r.get("head", "still") == head and r["layout"] == "screens"]
            auto = [r for r in rows if r["chain"] == "auto"]
            fixed = [r for r in rows if r["chain"] != "auto"]
            if not auto or not fixed:
                continue
            best = max(fixed, key=lambda r: r["remote_hz"])
            a = auto[0]
            lines.append(f"| {LINKS[link]['name']} | {head} | {chain_text(a)} | {a['remote_hz']:.1f} | {best['chain']} | {best['remote_hz']:.1f} | "
                         f"{a['remote_hz'] / best['remote_hz']:.2f} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("bin_dir")
    parser.add_argument("--links", default="a")
    parser.add_argument("--rows", default="table2", choices=("table2", "quick", "all"))
    parser.add_argument("--seconds", type=float, default=10)
    parser.add_argument("--warmup", type=float, default=3)
    parser.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    parser.add_argument("--fresh", action="store_true", help="measure the rows of these links again")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    store = os.path.join(args.out, "e2e.json")
    links = args.links.split(",")
    results = json.load(open(store)) if os.path.exists(store) else []
    if args.fresh:  # the links asked for start over; the others' rows stay
        results = [r for r in results if r["link"] not in links]
    rows = rows_of(args.rows, links)
    todo = [r for r in rows if not any(key_of(x) == r for x in results)]
    print(f"e2e: {len(rows)} rows, {len(todo)} to measure, about {len(todo) * (args.seconds + args.warmup + 8):.0f} s "
          f"({args.seconds:g} s each after {args.warmup:g} s of warm-up); results kept row by row in {store}", flush=True)
    for i, (link, layout, chain, head) in enumerate(todo):
        print(f"e2e: [{i + 1}/{len(todo)}] {LINKS[link]['name']}, {head} head, {layout}, {chain} ...", end="", flush=True)
        r = measure(os.path.abspath(args.bin_dir), link, layout, chain, head, args.seconds, args.warmup)
        identity = run_identity()
        r.update(commit=identity["commit"] + ("" if identity["clean"] else "+changes"), date=identity["date"])
        print(f"{' -> ' + chain_text(r) if chain == 'auto' else ''} local {r['local_hz']:.0f} Hz, {r['mb_per_s']:.1f} MB/s, latency {r['latency_s']:.2f} s, remote {r['remote_hz']:.1f} Hz, "
              f"depth {r['depth_pct']:.1f} %, RGB {r['rgb_pct']:.1f} %", flush=True)
        results.append(r)
        with open(store, "w") as f:
            json.dump(results, f, indent=1)
    order = {r: i for i, r in enumerate(rows)}
    shown = sorted([r for r in results if key_of(r) in order], key=lambda r: order[key_of(r)])
    text = table(shown) + "\n\ncodecs.auto against the best fixed chain of each link (screens layout):\n\n" + auto_against_fixed(shown)
    with open(os.path.join(args.out, "e2e.md"), "w") as f:
        f.write(text + "\n")
    print(text)
    subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "plot_e2e.py"), store,
                    os.path.join(args.out, "e2e.png")], check=False)


if __name__ == "__main__":
    main()
