#!/usr/bin/env python3
"""./run demo: the whole system on this machine. hrr-render-server ray-casts the motorbike (or its
built-in scene), hrr-launch --local starts the gateway and the small CAVE of config/demo-cave.json
(front, left, right, floor: one display node each), the head orbits for a while, and then it all
stops the way an operator stops it (SIGTERM to hrr-launch). Prints the status page's address while
it runs, then a summary; writes each screen's snapshot, an overview picture and the swap logs.
Ports are the kernel's choice (port 0), so two demos on one machine do not collide.

usage: run_demo.py BIN_DIR OUT_DIR [SECONDS [CONFIG]]   (CONFIG: another cluster config to run the same way;
its remote address and status port are replaced by this machine's)"""
import json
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
from PIL import Image  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
bin_dir, out_dir = (os.path.abspath(a) for a in sys.argv[1:3])
seconds = float(sys.argv[3]) if len(sys.argv) > 3 else 15.0
config_source = os.path.abspath(sys.argv[4]) if len(sys.argv) > 4 else os.path.join(ROOT, "config", "demo-cave.json")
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
    with urllib.request.urlopen(url, timeout=5) as r:
        return json.load(r)


try:
    server_log = open(os.path.join(out_dir, "server.log"), "w")
    server = subprocess.Popen([os.path.join(bin_dir, "hrr-render-server"), "--listen", "127.0.0.1:0"], stderr=subprocess.PIPE, text=True)
    children.append(server)
    port = wait_for_line(server, r"listening on [^ ]*:(\d+)", server_log, 120).group(1)
    print(f"demo: hrr-render-server listening on 127.0.0.1:{port} (log: {server_log.name})", flush=True)

    with open(config_source) as f:
        config = json.load(f)
    config["remote"] = dict(config["remote"], role="connect", address=f"127.0.0.1:{port}", tls=None)
    config["status"] = dict(config.get("status", {}), listen="127.0.0.1:0")
    config.setdefault("display", {}).setdefault("snapshot_dir", "snapshots")
    config_path = os.path.join(out_dir, "cluster.json")
    with open(config_path, "w") as f:
        json.dump(config, f, indent=1)
    for old in ("snapshots",):
        d = os.path.join(out_dir, old)
        if os.path.isdir(d):
            for name in os.listdir(d):
                os.remove(os.path.join(d, name))

    job_log = open(os.path.join(out_dir, "job.log"), "w")
    job = subprocess.Popen([os.path.join(bin_dir, "hrr-launch"), "--config", config_path, "--local"], cwd=out_dir,
                           stdout=job_log, stderr=subprocess.PIPE, text=True)
    children.insert(0, job)
    status_address = wait_for_line(job, r"status page on (http://[^ /]+)/", job_log, 60).group(1)
    print(f"demo: the status page is {status_address}/ (open it in a browser while the demo runs)", flush=True)

    start = time.monotonic()
    status = None
    while time.monotonic() - start < seconds:
        time.sleep(1)
        if job.poll() is not None:
            raise SystemExit(f"demo: the display cluster's job ended early (status {job.returncode}): see {job_log.name}")
        status = get_json(status_address + "/status")
        fps = " ".join(f"{n['local_fps']:.0f}" if n["local_fps"] is not None else "-" for n in status["nodes"])
        print(f"\rdemo: {time.monotonic() - start:4.0f}/{seconds:.0f} s  link {status['link']['state']:<10} "
              f"remote {status['frames']['per_s']:5.1f} frames/s  local frames/s per node {fps:<16} "
              f"in {status['link']['bandwidth_in_bps']['10s'] / 1e6:6.1f} Mbit/s", end="", flush=True)
    print()
    status = get_json(status_address + "/status")
    with open(os.path.join(out_dir, "status.json"), "w") as f:
        json.dump(status, f, indent=1)

    job.send_signal(signal.SIGTERM)  # as systemd stops it: hrr-launch relays it to rank 0
    took = time.monotonic()
    job.wait(timeout=20)
    took = time.monotonic() - took
    server.send_signal(signal.SIGTERM)
    server.wait(timeout=10)
    if job.returncode != 0:
        raise SystemExit(f"demo: the job exited with status {job.returncode}: see {job_log.name}")

    f, lat, link = status["frames"], status["latency_ms"], status["link"]
    print(f"demo: summary over {status['uptime_s']:.0f} s (stopped in {took:.1f} s)")
    print(f"  remote frames/s       {f['per_s']:.1f}   ({f['complete']} complete of {f['requested']} requested, {f['cut_off']} cut off, {f['spoiled']} spoiled)")
    for n in status["nodes"]:
        print(f"  node {n['rank']} ({', '.join(n['screens'])}): {n['local_fps'] or 0:.1f} local frames/s, {n['swaps']} swaps, "
              f"{n['late_swaps']} late, frame {n['presented_frame']} shown, {n['frames_dropped']} frames dropped")
    print(f"  bandwidth in          {link['bandwidth_in_bps']['10s'] / 1e6:.1f} Mbit/s over the last 10 s ({link['bytes_in'] / 1e6:.1f} MB in all)")
    print(f"  request->frame        p50 {lat['p50']:.0f} ms, p95 {lat['p95']:.0f} ms")
    print(f"  tiles left out        {status['tiles']['left_out']} of {status['tiles']['received']}")
    snapshots = os.path.join(out_dir, "snapshots")
    missing = [s["name"] for s in status["screens"] if not os.path.exists(os.path.join(snapshots, s["name"] + ".png"))]
    if missing:
        raise SystemExit(f"demo: no snapshot of {', '.join(missing)} in {snapshots}")
    if f["complete"] == 0 or any(n["presented_frame"] == 0 for n in status["nodes"]):
        raise SystemExit("demo: a node never showed a remote frame")
    # What the screens show: the fraction of each snapshot that is not its most common colour (the background).
    shown = {}
    for s in status["screens"]:
        image = Image.open(os.path.join(snapshots, s["name"] + ".png")).convert("RGB")
        shown[s["name"]] = 1 - max(c for c, _ in image.getcolors(image.width * image.height)) / (image.width * image.height)
    print("  geometry on screen     " + ", ".join(f"{name} {fraction:.0%}" for name, fraction in shown.items()))
    if max(shown.values()) < 0.01:
        raise SystemExit("demo: every screen shows only background: the scene is not where the screens look (scene.to_room)")
    overview = compose(status["screens"], snapshots, os.path.join(out_dir, "overview.png"))
    print(f"demo: snapshots {snapshots}/<screen>.png, overview {overview}, swap logs {out_dir}/swaps-<rank>.csv, logs {out_dir}/*.log")
finally:
    stop_all()
