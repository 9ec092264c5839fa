#!/usr/bin/env python3
"""./run demo: the whole system on this machine. hrr-render-server ray-casts the motorbike (or its
built-in scene), hrr-launch --local starts the gateway and the small CAVE of config/demo-cave.json
(front, left, right, floor: one display node each). The motorbike stands in the middle of the CAVE, so
large that it reaches every wall; the scripted head orbits through its fairing while a scripted wand
flies, turns, cuts and opens the menu; then it all stops the way an operator stops it (SIGTERM to
hrr-launch). Prints the status page's address while it runs, then a summary; writes each screen's
snapshot, an overview picture (the walls unfolded side by side) and the swap logs. The summary shows
what a visitor would see first: how much of each wall shows the model, and where two walls meet
(seams.py) whether one side is dark where the other shows geometry, or a step brighter.
Ports are the kernel's choice (port 0), so two demos on one machine do not collide.

With --backend gl the display nodes reproject on the GPU (display.backend gl: headless, llvmpipe where
there is no GPU), and two more short runs follow with the head still, one on the CPU and one on the GPU:
each screen's snapshot from the GPU must be the CPU's within 2 levels in at least 99.5 % of its pixels.

A wall that shows nothing at the end fails the demo, when it ran past the scripted wand's flight (which
brings the scene back where it started; a shorter run stops mid-flight, with the model flown aside). A seam is reported, and marked where it is dark on one side over
more than SEAM_DARK of its length or SEAM_STEP levels brighter on one side, but does not fail it: with the
head moving and a remote frame every 100-250 ms on this machine, the reprojection leaves rim holes that a
last snapshot may catch (bench/RESULTS.md, "Seamless walls").

usage: run_demo.py [--backend gl] BIN_DIR OUT_DIR [SECONDS [CONFIG]]   (CONFIG: another cluster config to run the
same way; its remote address and status port are replaced by this machine's)"""
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compose_overview import compose  # noqa: E402
from seams import seams  # noqa: E402
import numpy  # noqa: E402
from PIL import Image  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
args = sys.argv[1:]
backend = "offscreen"
if args[:1] == ["--backend"] and len(args) > 1:
    backend, args = args[1], args[2:]
if backend not in ("offscreen", "gl"):
    raise SystemExit(f"demo: no display backend '{backend}' (offscreen, gl)")
bin_dir, out_dir = (os.path.abspath(a) for a in args[0:2])
seconds = float(args[2]) if len(args) > 2 else 15.0
config_source = os.path.abspath(args[3]) if len(args) > 3 else os.path.join(ROOT, "config", "demo-cave.json")
# The demo's own CAVE is judged by what a visitor sees (another config may show what it likes): every wall
# shows the model. Seams (seams.py) are marked when dark on one side over more than SEAM_DARK of the edge
# where geometry crosses it, or SEAM_STEP levels brighter on one side.
own_cave = len(args) <= 3
SEAM_DARK, SEAM_STEP = 0.05, 12
os.makedirs(out_dir, exist_ok=True)
children = []


def stop_all():
    for p in children:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in children:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()


def wait_for_line(process, pattern, log, timeout):
    """The first line of `process`'s stderr that matches, every line copied to `log`; the rest is copied on."""
    found = {}
    event = threading.Event()

    def pump():
        for line in process.stderr:
            log.write(line)
            log.flush()
            if not event.is_set():
                m = re.search(pattern, line)
                if m:
                    found["match"] = m
                    event.set()
        event.set()

    threading.Thread(target=pump, daemon=True).start()
    event.wait(timeout)
    if "match" not in found:
        raise SystemExit(f"demo: no '{pattern}' within {timeout:.0f} s: see {log.name}")
    return found["match"]


def get_json(url):
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            return json.load(r)
    except (OSError, ValueError) as e:
        raise SystemExit(f"demo: no status from {url}: {e}")


def job_config(base, port, **display):
    """The cluster config for a run here: the remote is this machine's render server, the status port the kernel's."""
    config = json.loads(json.dumps(base))
    config["remote"] = dict(config["remote"], role="connect", address=f"127.0.0.1:{port}", tls=None)
    config["status"] = dict(config.get("status", {}), listen="127.0.0.1:0")
    config.setdefault("display", {}).setdefault("snapshot_dir", "snapshots")
    config["display"].update(display)
    return config


def navigation_of(status, scene_to_room):
    """How far N (CONFIG.md §4a) has moved the scene: metres and degrees, from /status's N · scene.to_room."""
    m = status.get("navigation", {}).get("to_room")
    if not m:
        return 0.0, 0.0
    # N = (N · S) · S⁻¹; S is affine, so N's translation and rotation follow from the columns.
    ns = numpy.array(m, dtype=float).reshape(4, 4).T
    s = numpy.array(scene_to_room, dtype=float).reshape(4, 4).T
    n = ns @ numpy.linalg.inv(s)
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (numpy.trace(n[:3, :3]) - 1) / 2))))
    return float(numpy.linalg.norm(n[:3, 3])), angle


def run_job(config, out, seconds, still=False):
    """hrr-launch --local on `config` in `out`: for `seconds` with a progress line, or (still) until every node has
    shown a remote frame and drawn it once more; then stopped as an operator stops it. The last /status, how
    long the stop took, and the farthest the scene was flown and turned (metres, degrees) on the way and whether
    the wand's menu was seen open."""
    os.makedirs(out, exist_ok=True)
    config_path = os.path.join(out, "cluster.json")
    with open(config_path, "w") as f:
        json.dump(config, f, indent=1)
    snapshots = os.path.join(out, "snapshots")
    if os.path.isdir(snapshots):
        for name in os.listdir(snapshots):
            os.remove(os.path.join(snapshots, name))
    job_log = open(os.path.join(out, "job.log"), "w")
    job = subprocess.Popen([os.path.join(bin_dir, "hrr-launch"), "--config", config_path, "--local"], cwd=out,
                           stdout=job_log, stderr=subprocess.PIPE, text=True)
    children.insert(0, job)
    status_address = wait_for_line(job, r"status page on (http://[^ /]+)/", job_log, 60).group(1)
    if not still:
        print(f"demo: the status page is {status_address}/ (open it in a browser while the demo runs)", flush=True)
    start = time.monotonic()
    status = None
    shown_at = None
    farthest = (0.0, 0.0, False)
    scene_to_room = config.get("scene", {}).get("to_room", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    while time.monotonic() - start < seconds:
        time.sleep(0.5 if still else 1)
        if job.poll() is not None:
            raise SystemExit(f"demo: the display cluster's job ended early (status {job.returncode}): see {job_log.name}")
        status = get_json(status_address + "/status")
        moved, turned = navigation_of(status, scene_to_room)
        farthest = (max(farthest[0], moved), max(farthest[1], turned), farthest[2] or status.get("menu", {}).get("open", False))
        if still:
            if shown_at is None and status["nodes"] and all((n["presented_frame"] or 0) > 0 for n in status["nodes"]):
                shown_at = time.monotonic()
            if shown_at is not None and time.monotonic() - shown_at > 1.5:
                break
            continue
        fps = " ".join(f"{n['local_fps']:.0f}" if n["local_fps"] is not None else "-" for n in status["nodes"])
        print(f"\rdemo: {time.monotonic() - start:4.0f}/{seconds:.0f} s  link {status['link']['state']:<10} "
              f"remote {status['frames']['per_s']:5.1f} frames/s  local frames/s per node {fps:<16} "
              f"in {status['link']['bandwidth_in_bps']['10s'] / 1e6:6.1f} Mbit/s", end="", flush=True)
    if not still:
        print()
    elif shown_at is None:
        raise SystemExit(f"demo: a node showed no remote frame within {seconds:.0f} s: see {job_log.name}")
    status = get_json(status_address + "/status")
    with open(os.path.join(out, "status.json"), "w") as f:
        json.dump(status, f, indent=1)
    job.send_signal(signal.SIGTERM)  # as systemd stops it: hrr-launch relays it to rank 0
    took = time.monotonic()
    try:
        job.wait(timeout=20)
    except subprocess.TimeoutExpired:
        raise SystemExit(f"demo: the job did not stop within 20 s of SIGTERM: see {job_log.name}")
    took = time.monotonic() - took
    children.remove(job)
    job_log.close()
    if job.returncode != 0:
        raise SystemExit(f"demo: the job exited with status {job.returncode}: see {job_log.name}")
    missing = [sc["name"] for sc in status["screens"] if not os.path.exists(os.path.join(snapshots, sc["name"] + ".png"))]
    if missing:
        raise SystemExit(f"demo: no snapshot of {', '.join(missing)} in {snapshots}")
    return status, took, farthest


def gpu_against_cpu(base, port, levels=2, share=0.995):
    """The head still, once on the CPU and once on the GPU: each screen's snapshot from the GPU is the CPU's within
    `levels` in at least `share` of its pixels."""
    head = base.get("tracking", {}).get("head", [0, 1.7, 0])
    works = {}
    for name, which in (("cpu", "offscreen"), ("gpu", "gl")):
        config = job_config(base, port, backend=which)
        config["tracking"] = {"source": "static", "head": head}
        config["interaction"] = {}  # no scripted wand: nothing moves
        config.setdefault("views", {})["refresh"] = False  # both runs compare the same one frame, not whether a refresh came
        works[name] = os.path.join(out_dir, f"still-{name}")
        status, _, _ = run_job(config, works[name], 60, still=True)
    print(f"demo: the head still at {head}, each screen on the GPU against the CPU (within {levels} levels):")
    worst = 1.0
    for sc in status["screens"]:
        cpu = Image.open(os.path.join(works["cpu"], "snapshots", sc["name"] + ".png")).convert("RGBA")
        gpu = Image.open(os.path.join(works["gpu"], "snapshots", sc["name"] + ".png")).convert("RGBA")
        if cpu.size != gpu.size:
            raise SystemExit(f"demo: {sc['name']}: the GPU's snapshot is {gpu.size}, the CPU's {cpu.size}")
        differ = sum(1 for a, b in zip(cpu.getdata(), gpu.getdata()) if max(abs(x - y) for x, y in zip(a, b)) > levels)
        pixels = cpu.size[0] * cpu.size[1]
        worst = min(worst, 1 - differ / pixels)
        print(f"  {sc['name']:<8} {differ} of {pixels} pixels differ ({100 * differ / pixels:.2f} %)")
    if worst < share:
        raise SystemExit(f"demo: a screen on the GPU is not the CPU's (only {100 * worst:.2f} % of its pixels within {levels} levels)")
    print(f"demo: every screen on the GPU is the CPU's within {levels} levels in at least {100 * worst:.2f} % of its pixels")


try:
    server_log = open(os.path.join(out_dir, "server.log"), "w")
    server = subprocess.Popen([os.path.join(bin_dir, "hrr-render-server"), "--listen", "127.0.0.1:0"], stderr=subprocess.PIPE, text=True)
    children.append(server)
    port = wait_for_line(server, r"listening on [^ ]*:(\d+)", server_log, 120).group(1)
    print(f"demo: hrr-render-server listening on 127.0.0.1:{port} (log: {server_log.name})", flush=True)

    with open(config_source) as f:
        base = json.load(f)
    status, took, (flown, turned, menu_opened) = run_job(job_config(base, port, backend=backend), out_dir, seconds)

    f, lat, link = status["frames"], status["latency_ms"], status["link"]
    print(f"demo: summary over {status['uptime_s']:.0f} s (stopped in {took:.1f} s){', reprojected on the GPU' if backend == 'gl' else ''}")
    print(f"  remote frames/s       {f['per_s']:.1f}   ({f['complete']} complete of {f['requested']} requested, {f['cut_off']} cut off, {f['spoiled']} spoiled)")
    for n in status["nodes"]:
        print(f"  node {n['rank']} ({', '.join(n['screens'])}): {n['local_fps'] or 0:.1f} local frames/s, {n['swaps']} swaps, "
              f"{n['late_swaps']} late, frame {n['presented_frame']} shown, {n['frames_dropped']} frames dropped")
    print(f"  bandwidth in          {link['bandwidth_in_bps']['10s'] / 1e6:.1f} Mbit/s over the last 10 s ({link['bytes_in'] / 1e6:.1f} MB in all)")
    print(f"  request->frame        p50 {lat['p50']:.0f} ms, p95 {lat['p95']:.0f} ms")
    print(f"  tiles left out        {status['tiles']['left_out']} of {status['tiles']['received']}")
    # The scripted wand (interaction.script): a flight, a turn and back, a cut with the clipping plane, the menu.
    clip = next((p for p in status.get("parameters", []) if p["name"] == "clip_plane"), None)
    cut = clip is not None and any(v != 0 for v in clip["value"])
    print(f"  navigation            flown up to {flown:.2f} m, turned up to {turned:.0f}° ({status['navigation']['mode']}), "
          f"{'cut by the plane ' + str([round(v, 3) for v in clip['value']]) if cut else 'no cut'}, "
          f"the menu {'opened' if menu_opened else 'never seen open'}, {status['refresh']['count']} lossless refresh(es) "
          f"({status['refresh']['state']})")
    snapshots = os.path.join(out_dir, "snapshots")
    if f["complete"] == 0 or any(n["presented_frame"] == 0 for n in status["nodes"]):
        raise SystemExit("demo: a node never showed a remote frame")
    # What the screens show: the fraction of each snapshot that is not its most common colour (the background).
    shown = {}
    for sc in status["screens"]:
        image = Image.open(os.path.join(snapshots, sc["name"] + ".png")).convert("RGB")
        shown[sc["name"]] = 1 - max(c for c, _ in image.getcolors(image.width * image.height)) / (image.width * image.height)
    print("  geometry on screen     " + ", ".join(f"{name} {fraction:.0%}" for name, fraction in shown.items()))
    if max(shown.values()) < 0.01:
        raise SystemExit("demo: every screen shows only background: the scene is not where the screens look (scene.to_room)")
    overview = compose(status["screens"], snapshots, os.path.join(out_dir, "overview.png"))
    # The scripted wand's flight, when it ends: only then is the model back in the middle of the CAVE.
    script = base.get("interaction", {}).get("script") or {}
    flight_s = None if script.get("repeat") else sum(s.get("for_s", 1) for s in script.get("steps", []))  # for_s defaults to 1 (docs/configuration.md)
    if own_cave and flight_s is not None and seconds >= flight_s and min(shown.values()) < 0.01:
        raise SystemExit(f"demo: {min(shown, key=shown.get)} shows only background: the model should reach every wall (see {overview})")
    # Where the walls meet: the same points of the scene on both sides, so the same geometry in the same shade.
    for s in seams(status["screens"], snapshots):
        if s["geometry"] < 0.05:
            continue  # hardly anything crosses this edge: nothing to judge
        step = f"{s['step']:.1f} levels" if s["step"] is not None else "-"
        mark = ""
        if s["dark"] > SEAM_DARK or (s["step"] or 0) > SEAM_STEP:
            mark = f"  <- {'dark on one side' if s['dark'] > SEAM_DARK else 'a step in brightness'} (see {overview})"
        print(f"  seam {s['seam']:<26} geometry on {s['geometry']:.0%} of it, dark on one side {s['dark']:.1%}, brightness step {step}{mark}")
    print(f"demo: snapshots {snapshots}/<screen>.png, overview {overview}, swap logs {out_dir}/swaps-<rank>.csv, logs {out_dir}/*.log")
    if backend == "gl":
        gpu_against_cpu(base, port)
    server.send_signal(signal.SIGTERM)
    server.wait(timeout=10)
finally:
    stop_all()
