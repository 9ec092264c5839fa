#!/usr/bin/env python3
"""Flying with the remote stalled, end to end (CONFIG.md §4a, §5): the render server, `hrr-launch --local`
and two display nodes, the head and the wand from JSON datagrams on UDP. Once every node shows the
remote's frame, the render server is stopped (SIGSTOP: the link stays up, nothing more is rendered)
and the wand pushes the joystick fully forward for one second, pointing along −z:
- N is what CONFIG.md §4a makes of it: the scene came speed_mps × the push's length nearer (+z), no
  other component changed, and /status `navigation` says so;
- every screen's presented image (its snapshot) is the newest frame reprojected for that N, judged
  against the same screen rendered directly for the flown scene by the reference renderer
  (render_reference, scene.to_room = N · scene.to_room): its silhouette matches (IoU of the pixels that
  show geometry), it is nearer the flown reference than the unflown one, and its colours are within a
  stated PSNR (the reprojected frame keeps the shading it was rendered with);
- `motion_to_photon_ms` has samples, p50 ≤ p99, and p99 under a second, though nothing came from the
  remote all the while.

usage: navigation_job.py HRR-LAUNCH HRR-RENDER-SERVER RENDER-REFERENCE"""
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from PIL import Image

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from job_checks import Problems  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402
from wand import Wand, free_udp_port  # noqa: E402

launcher, render_server, reference = (os.path.abspath(a) for a in sys.argv[1:4])
problems = Problems()
check = problems.check
SPEED_MPS = 0.4
RATE_HZ = 30
HEAD = [0.1, 1.4, 0.2]
WAND_AT = [0.2, 1.0, 0.0]  # pointing along −z: the identity rotation


def geometry_mask(image, background):
    return [p != background for p in image.getdata()]


def compare(shown, wanted, background):
    """IoU of the geometry both show and PSNR over the pixels where either shows geometry."""
    a, b = geometry_mask(shown, background), geometry_mask(wanted, background)
    both = sum(1 for x, y in zip(a, b) if x and y)
    either = sum(1 for x, y in zip(a, b) if x or y)
    pairs = [(p, q) for p, q, x, y in zip(shown.getdata(), wanted.getdata(), a, b) if x or y]
    squared = sum((u - v) ** 2 for p, q in pairs for u, v in zip(p, q))
    mse = squared / max(1, 3 * len(pairs))
    return {"iou": both / max(1, either), "psnr": math.inf if mse == 0 else 10 * math.log10(255 * 255 / mse),
            "geometry": sum(b) / len(b)}


def render_reference(work, config, to_room, name):
    flown = json.loads(json.dumps(config))
    flown["scene"]["to_room"] = to_room
    flown["tracking"] = {"source": "static", "head": HEAD}
    path = write_config(work, flown, name + ".json")
    subprocess.run([reference, path, os.path.join(work, name)], check=True, stdout=subprocess.DEVNULL)
    return os.path.join(work, name)


work = tempfile.mkdtemp(prefix="hrr-navigation-")
job = server = None
try:
    server, server_port = start_render_server(render_server)
    tracking_port = free_udp_port()
    config = motorbike_wall_config(
        server_port, 2, 256,
        codecs={"color": "rgba8", "color_entropy": "lz4", "depth": "f32", "depth_entropy": "lz4"},
        views={"layout": "screens", "scale": 1, "refresh": False},
        tracking={"source": "json", "bind": "127.0.0.1", "port": tracking_port, "head": HEAD},
        interaction={"navigation": "fly", "speed_mps": SPEED_MPS},
        display={"rate_hz": RATE_HZ, "reprojection": "mesh", "background": [0.2, 0.3, 0.4], "wand_ray": False})
    path = write_config(work, config)
    job = ClusterJob(launcher, path, work)
    wand = Wand(tracking_port, HEAD, WAND_AT)
    job.wait_until(lambda s: s["frames"]["complete"] >= 1 and all(n["presented_frame"] >= 1 for n in s["nodes"])
                   and s["navigation"]["wand"]["tracked"], 60, "a frame on every node and the wand tracked")
    before = job.status()
    os.kill(server.pid, signal.SIGSTOP)  # the remote stalls: the link stays up, no frame comes
    pushed_from = wand.push(1.0)
    time.sleep(1.0)  # the second of joystick this test is about, not a wait
    released_at = wand.push(0.0)
    # A tick of the gateway has seen the joystick let go: N flies no further.
    after = job.wait_until(lambda s: s["navigation"]["wand"]["axes"] == [0, 0], 10, "the joystick let go")
    check(after["link"]["state"] == "up", f"the link went {after['link']['state']} while the remote was stalled")
    check(after["frames"]["complete"] == before["frames"]["complete"], "a frame came from the stalled remote")
    n0, n1 = before["navigation"]["to_room"], after["navigation"]["to_room"]
    pushed_s = released_at - pushed_from
    flown = n1[14] - n0[14]
    # Each tick flies dt of the push: the push's length, give or take the ticks at its ends.
    slack = SPEED_MPS * (2.5 / RATE_HZ + 0.02)
    print(f"pushed {pushed_s:.3f} s: the scene came {flown:.4f} m nearer (expected {SPEED_MPS * pushed_s:.4f} ± {slack:.4f}); "
          f"to_room {[round(v, 4) for v in n1]}", flush=True)
    check(abs(flown - SPEED_MPS * pushed_s) <= slack, f"flown {flown:.4f} m in {pushed_s:.3f} s at {SPEED_MPS} m/s")
    check(all(abs(n1[i] - n0[i]) < 1e-9 for i in range(16) if i != 14), "N changed more than the translation along z")
    mtp = after["motion_to_photon_ms"]
    print(f"motion_to_photon_ms with the remote stalled: p50 {mtp['p50']}, p99 {mtp['p99']}, {mtp['samples']} samples", flush=True)
    check(mtp["samples"] >= 30 and mtp["p50"] is not None and mtp["p99"] is not None, f"motion_to_photon_ms: {mtp}")
    if mtp["p50"] is not None and mtp["p99"] is not None:
        check(0 <= mtp["p50"] <= mtp["p99"] < 1000, f"motion_to_photon_ms: {mtp}")
    # The nodes drew the last tick: a second of swaps more on each (reported once a second).
    swapped = {n["rank"]: n["swaps"] for n in after["nodes"]}
    job.wait_until(lambda s: all(n["swaps"] >= swapped[n["rank"]] + RATE_HZ for n in s["nodes"]), 10, "a second of swaps after the flight")
    wand.stop()
    code = job.stop(timeout=30)  # the snapshots: what every screen showed last, drawn for the flown N
    check(code == 0, f"hrr-launch exited {code}")
    job = None
    flown_reference = render_reference(work, config, n1, "flown")
    still_reference = render_reference(work, config, n0, "still")
    for screen in ("left", "right"):
        shown = Image.open(os.path.join(work, "snapshots", screen + ".png")).convert("RGB")
        wanted = Image.open(os.path.join(flown_reference, screen + ".png")).convert("RGB")
        unflown = Image.open(os.path.join(still_reference, screen + ".png")).convert("RGB")
        background = (51, 77, 102)
        r = compare(shown, wanted, background)
        s = compare(shown, unflown, background)
        print(f"{screen:5s}: against the flown reference IoU {r['iou']:.3f}, PSNR {r['psnr']:.1f} dB (geometry {r['geometry']:.0%}); "
              f"against the unflown one IoU {s['iou']:.3f}, PSNR {s['psnr']:.1f} dB", flush=True)
        check(r["geometry"] >= 0.05, f"{screen}: the flown reference shows only background: a check that could not fail")
        check(r["iou"] >= 0.9, f"{screen}: the silhouette is not the flown scene's (IoU {r['iou']:.3f})")
        check(r["iou"] >= s["iou"] + 0.05, f"{screen}: no nearer the flown scene than the unflown one (IoU {r['iou']:.3f} vs {s['iou']:.3f})")
        # The colours: the reprojected frame keeps the shading it was rendered with (the light at the head,
        # the scene 0.4 m farther), the reference shades the flown scene anew.
        check(r["psnr"] >= 16 and r["psnr"] >= s["psnr"] + 3,
              f"{screen}: PSNR {r['psnr']:.1f} dB against the flown reference, {s['psnr']:.1f} dB against the unflown one")
finally:
    if job:
        job.stop()
    if server:
        try:
            os.kill(server.pid, signal.SIGCONT)
        except OSError:
            pass
        stop_process(server)

problems.verdict("navigation: every screen flown as CONFIG.md says, with the remote stalled")
shutil.rmtree(work, ignore_errors=True)
