#!/usr/bin/env python3
"""Navigation in the CAVE (issue 27, CONFIG.md §4a, §5), three measurements, one JSON on stdout:

latency: `motion_to_photon_ms` (a tracking datagram that moved the head or N arrives → the last node's swap
  drawn with it, on the gateway's clock) while the wand's joystick is held fully forward for `--seconds`,
  its datagrams at 100 Hz as a tracker sends them: with the remote rendering at its full rate, and with it
  stalled (SIGSTOP: the link stays up, no frame comes). The render server on all cores, the gateway and two
  display nodes of 480² (the front wall of the tests), at display.rate_hz 60. Each condition `--repetitions`
  times, a fresh job each.

flight: a scripted wand (interaction.script) flying through the motorbike for 10 s (forward, a turn, and
  forward again) over link b (10 MB/s, 200 ms RTT through hrr-link-relay), the head still, for each
  reprojection method: the slowest node's local rate, the remote rate, and the share of each screen's
  pixels that showed holes (the nodes' hole_fraction, about once a second, its mean and max over the flight).

cut: the render server's time for the motorbike at 1440² (render_bench, all cores) with no clip_plane, with
  one through its centre cutting the near half away, and with one beyond it that cuts nothing (the cost of
  trimming every ray's interval): min, median and max of `--repetitions` + 2 repetitions.

usage: run_navigation.py BIN_DIR [--seconds S] [--repetitions N] [--methods a,b]"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from cluster_job import ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from render_server import start_link_relay, start_render_server, stop_process  # noqa: E402
from results_md import run_identity  # noqa: E402
from wand import Wand, free_udp_port  # noqa: E402

HEAD = [0.0, 1.4, 0.3]
WAND_AT = [0.15, 1.1, 0.1]
LINK_B = {"delay_ms": 100, "rate_mbit": 80}
FLIGHT = [{"for_s": 1}, {"for_s": 3, "axes": [0, 0.5]}, {"for_s": 3, "axes": [0.6, 0.3]}, {"for_s": 3, "axes": [0, 0.5]}]


def wait_for_frames(job):
    job.wait_until(lambda s: s["frames"]["complete"] >= 1 and all(n["presented_frame"] >= 1 for n in s["nodes"]), 120,
                   "a frame on every node")


def latency(bin_dir, stalled, seconds):
    work = tempfile.mkdtemp(prefix="hrr-navigation-")
    server, port = start_render_server(os.path.join(bin_dir, "hrr-render-server"), threads=None)
    tracking_port = free_udp_port()
    job = wand = None
    try:
        config = motorbike_wall_config(port, 2, 480, views={"layout": "screens", "refresh": False},
                                       tracking={"source": "json", "bind": "127.0.0.1", "port": tracking_port, "head": HEAD},
                                       display={"rate_hz": 60, "wand_ray": True})
        job = ClusterJob(os.path.join(bin_dir, "hrr-launch"), write_config(work, config), work)
        wand = Wand(tracking_port, HEAD, WAND_AT)
        wait_for_frames(job)
        time.sleep(1.0)
        before = job.status()
        if stalled:
            os.kill(server.pid, signal.SIGSTOP)
        wand.push(1.0)
        time.sleep(seconds)
        after = job.status()
        wand.push(0.0)
        if stalled:
            os.kill(server.pid, signal.SIGCONT)
        m = after["motion_to_photon_ms"]
        fps = [n["local_fps"] for n in after["nodes"] if n["local_fps"] is not None]
        return {"stalled": stalled, "seconds": seconds, "p50_ms": m["p50"], "p99_ms": m["p99"],
                "samples": m["samples"] - before["motion_to_photon_ms"]["samples"], "abandoned": m["abandoned"],
                "remote_frames": after["frames"]["complete"] - before["frames"]["complete"],
                "local_hz_min": min(fps) if fps else 0, "flown_m": abs(after["navigation"]["to_room"][14] - before["navigation"]["to_room"][14])}
    finally:
        if wand:
            wand.stop()
        if job:
            job.stop()
        try:
            os.kill(server.pid, signal.SIGCONT)
        except OSError:
            pass
        stop_process(server)


def flight(bin_dir, method):
    work = tempfile.mkdtemp(prefix="hrr-flight-")
    server, server_port = start_render_server(os.path.join(bin_dir, "hrr-render-server"), threads=None)
    relay = job = None
    try:
        relay, relay_port = start_link_relay(os.path.join(bin_dir, "hrr-link-relay"), server_port, "--delay-ms", str(LINK_B["delay_ms"]),
                                             "--rate-mbit", str(LINK_B["rate_mbit"]), "--buffer-kib", "2048")
        config = motorbike_wall_config(relay_port, 2, 480, views={"layout": "screens", "refresh": False},
                                       tracking={"source": "static", "head": HEAD},
                                       interaction={"navigation": "fly", "speed_mps": 0.5, "turn_dps": 30,
                                                    "script": {"repeat": False, "steps": FLIGHT}},
                                       display={"rate_hz": 60, "reprojection": method, "wand_ray": False})
        job = ClusterJob(os.path.join(bin_dir, "hrr-launch"), write_config(work, config), work)
        wait_for_frames(job)
        # The script runs from the gateway's start: wait for its first step's end, then sample the flight.
        start = job.status()
        holes, local = [], []
        time.sleep(max(0.0, 1.0 - start["uptime_s"]))
        a, ta = job.status(), time.monotonic()
        while time.monotonic() - ta < 9.0:
            time.sleep(1.0)
            s = job.status()
            holes += [n["hole_fraction"] for n in s["nodes"] if n["hole_fraction"] is not None]
            local.append(min(n["local_fps"] or 0 for n in s["nodes"]))
        b, tb = job.status(), time.monotonic()
        return {"method": method, "seconds": tb - ta, "remote_hz": (b["frames"]["complete"] - a["frames"]["complete"]) / (tb - ta),
                "local_hz_min": min(local), "hole_fraction_mean": sum(holes) / max(1, len(holes)), "hole_fraction_max": max(holes, default=0),
                "latency_p50_ms": b["latency_ms"]["p50"], "flown_m": abs(b["navigation"]["to_room"][14] - a["navigation"]["to_room"][14])}
    finally:
        if job:
            job.stop()
        for p in (relay, server):
            if p:
                stop_process(p)


def cut(bin_dir, repetitions):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([os.path.join(bin_dir, "render_bench"), "--benchmark_filter=one timestep", f"--benchmark_repetitions={repetitions}",
                        f"--benchmark_out={out.name}", "--benchmark_out_format=json"], check=True, stdout=subprocess.DEVNULL)
        runs = json.load(open(out.name))["benchmarks"]
    figures = {}
    for b in runs:
        if b.get("run_type") != "iteration":
            continue
        what = b["run_name"].split("|")[2].split("/")[0]
        figures.setdefault(what, []).append(b["real_time"])
    return [{"what": what, "ms": {"min": min(v), "median": sorted(v)[len(v) // 2], "max": max(v)}, "repetitions": len(v)}
            for what, v in figures.items()]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("bin_dir")
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--methods", default="points,mesh,mesh-holes,adaptive")
    a = p.parse_args()
    a.bin_dir = os.path.abspath(a.bin_dir)
    runs = []
    for r in range(a.repetitions):
        for stalled in (False, True):  # interleaved: a noisy minute falls on both
            runs.append(latency(a.bin_dir, stalled, a.seconds))
            print(f"latency {'stalled' if stalled else 'full rate'} #{r + 1}: {runs[-1]}", file=sys.stderr, flush=True)
    flights = []
    for method in a.methods.split(","):
        flights.append(flight(a.bin_dir, method))
        print(f"flight {method}: {flights[-1]}", file=sys.stderr, flush=True)
    cuts = cut(a.bin_dir, a.repetitions + 2)
    print(f"cut: {cuts}", file=sys.stderr, flush=True)
    print(json.dumps({**run_identity(), "command": " ".join(["bench/navigation/run_navigation.py", *sys.argv[1:]]),
                      "cores": os.cpu_count(), "latency": runs, "flight": flights, "cut": cuts}, indent=1))


if __name__ == "__main__":
    main()
