#!/usr/bin/env python3
"""Static pose, end to end (CONFIG.md §1, §2): the render server, `hrr-launch --local` and two display
nodes showing their screens as the remote rendered them (`asis`, the `screens` layout at full
scale). Each screen's presented image (its snapshot) is compared with the same screen rendered
directly by the reference renderer (render_reference):
- lossless chain (RGBA8 + LZ4 colour, F32 + LZ4 depth): identical, every pixel;
- the default lossy chain (JPEG q90 4:4:4, QUANT24 + LZ4): over the pixels where either image shows
  geometry (the background is the same in both by construction), PSNR at least 30 dB and under 5 %
  of them more than 32 levels off (a depth edge may move by a pixel: background on one side).

usage: static_pose_job.py HRR-LAUNCH HRR-RENDER-SERVER RENDER-REFERENCE"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

from PIL import Image

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402

launcher, render_server, reference = (os.path.abspath(a) for a in sys.argv[1:4])
problems = []


def run_job(codecs, work):
    server, port = start_render_server(render_server)
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{port}"},
        "codecs": codecs,
        "views": {"layout": "screens", "scale": 1},
        "scene": {"to_room": [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1]},
        "tracking": {"source": "static", "head": [0.1, 1.4, 0.2]},
        "display": {"rate_hz": 30, "reprojection": "asis", "background": [0.2, 0.3, 0.4]},
        "nodes": [{"rank": 1}, {"rank": 2}],
        "screens": [
            {"name": "left", "node": 1, "size": [400, 400], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [0, 0, -1.5], "top_left": [-1.5, 1.5, -1.5]},
            {"name": "right", "node": 2, "size": [400, 400], "bottom_left": [0, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [0, 1.5, -1.5]},
        ],
        "status": {"listen": "127.0.0.1:0"},
    }
    path = os.path.join(work, "cluster.json")
    with open(path, "w") as f:
        json.dump(config, f)
    job = None
    try:
        job = ClusterJob(launcher, path, work)
        # Every node presents the one frame a still head needs, and has swapped with it a while.
        job.wait_until(lambda s: all(n["presented_frame"] >= 1 and n["swaps"] >= 10 for n in s["nodes"]), 60, "a frame on every node")
        code = job.stop(timeout=30)
        if code != 0:
            raise SystemExit(f"hrr-launch exited {code}:\n" + "".join(job.log[-30:]))
    finally:
        if job:
            job.stop()
        stop_process(server)
    subprocess.run([reference, path, os.path.join(work, "reference")], check=True, stdout=subprocess.DEVNULL)


def compare(work, screen):
    shown = Image.open(os.path.join(work, "snapshots", screen + ".png")).convert("RGB")
    wanted = Image.open(os.path.join(work, "reference", screen + ".png")).convert("RGB")
    if shown.size != wanted.size:
        return None
    pixels = shown.size[0] * shown.size[1]
    background = max(wanted.getcolors(pixels))[1]
    # The pixels where either image shows geometry: the background matches by construction and would
    # only dilute the error.
    pairs = [(a, b) for a, b in zip(shown.getdata(), wanted.getdata()) if a != background or b != background]
    diffs = [max(abs(x - y) for x, y in zip(a, b)) for a, b in pairs]
    squared = sum((x - y) ** 2 for a, b in pairs for x, y in zip(a, b))
    mse = squared / max(1, 3 * len(pairs))
    return {"psnr": math.inf if mse == 0 else 10 * math.log10(255 * 255 / mse), "differing": sum(1 for d in diffs if d > 0),
            "far_off": sum(1 for d in diffs if d > 32) / max(1, len(pairs)), "max": max(diffs, default=0), "geometry": len(pairs) / pixels}


works = []
for name, codecs, lossless in (
        ("lossless", {"color": "rgba8", "color_entropy": "lz4", "depth": "f32", "depth_entropy": "lz4"}, True),
        ("lossy", {"color": "jpeg", "jpeg_quality": 90, "jpeg_subsampling": "444", "depth": "quant24", "depth_entropy": "lz4"}, False)):
    work = tempfile.mkdtemp(prefix=f"hrr-static-{name}-")
    works.append(work)
    run_job(codecs, work)
    for screen in ("left", "right"):
        r = compare(work, screen)
        if r is None:
            problems.append(f"{name} {screen}: the snapshot's size is not the screen's")
            continue
        if r["geometry"] < 0.02:
            problems.append(f"{name} {screen}: the reference shows only background ({r['geometry']:.1%}): a test that could not fail")
        print(f"{name:8s} {screen:5s}: geometry {r['geometry']:.0%}, PSNR {r['psnr']:.1f} dB, {r['differing']} pixels differ, "
              f"{r['far_off']:.2%} by more than 32, max {r['max']}", flush=True)
        if lossless and r["differing"]:
            problems.append(f"lossless {screen}: {r['differing']} pixels differ from the reference (max {r['max']})")
        if not lossless and (r["psnr"] < 30 or r["far_off"] > 0.05):
            problems.append(f"lossy {screen}: PSNR {r['psnr']:.1f} dB, {r['far_off']:.2%} far off")

if problems:
    raise SystemExit("; ".join(problems) + f" (work directories kept: {', '.join(works)})")
for work in works:
    shutil.rmtree(work, ignore_errors=True)
print("static pose: every screen as the reference renders it")
