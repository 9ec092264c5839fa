#!/usr/bin/env python3
"""A moving head and two faults, end to end: the render server behind hrr-link-relay at 40 Mbit/s
(raw codecs, every tile sent: a remote rate of a few Hz), the gateway and three display nodes by
`hrr-launch --local` at 30 Hz, the head orbiting.

1. Moving pose: every node keeps its local rate while the remote rate is far lower, and new remote
   frames reach every node.
2. The server killed (SIGKILL) and started again on its port: the gateway sees the link go, the nodes
   keep presenting the last frame at their rate, the gateway reconnects, new frames reach every node.
3. Each node in turn stopped (SIGSTOP for 2.5 s): the first, the middle and the last display node, as
   the swap barrier's hard case is a node stopped right after it arrived, and which node that is matters
   to how its round ends (docs/RELIABILITY.md). The other nodes keep their rate (they do not wait for a
   node they know is late), the gateway holds its requests back while the stopped node's queue is full
   (and counts the frames on their way that it dropped for it), the stopped node counts its late swaps,
   no frame is dropped for the nodes that kept up, and afterwards every node shows new frames again.

Throughout, every tick that several nodes swapped shows the same remote frame on all of them (the
swap logs, CONFIG.md §5).

usage: faults_job.py HRR-LAUNCH HRR-RENDER-SERVER HRR-LINK-RELAY"""
import os
import signal
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, front_wall, write_config  # noqa: E402
from job_test import JobTest  # noqa: E402
from job_checks import check_swap_agreement  # noqa: E402
from render_server import start_link_relay, start_render_server, stop_process  # noqa: E402

test = JobTest("hrr-faults-", 3, "faults_job.py HRR-LAUNCH HRR-RENDER-SERVER HRR-LINK-RELAY")
launcher, render_server, relay_binary = test.programs
RATE_HZ = 30
problems, check, work = test.problems, test.check, test.work


job = server = relay = None
try:
    server, server_port = start_render_server(render_server)
    relay, relay_port = start_link_relay(relay_binary, server_port, "--rate-mbit", "40")
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{relay_port}", "reconnect_ms": [100, 400], "heartbeat_ms": 250,
                   "timeout_ms": 1500},
        "codecs": {"color": "rgba8", "color_entropy": "none", "depth": "f32", "depth_entropy": "none", "leave_out": []},
        "views": {"layout": "screens"},
        "scene": {"to_room": [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1]},
        "tracking": {"source": "scripted", "head": [0, 1.2, 0.3], "script": {"path": "orbit", "period_s": 4, "radius_m": 0.3}},
        "display": {"rate_hz": RATE_HZ, "reprojection": "adaptive", "swap_log": "swaps-{rank}.csv", "link_indicator_s": 1},
        **front_wall(3, 224),
        "status": {"listen": "127.0.0.1:0"},
    }
    path = write_config(work, config)
    job = ClusterJob(launcher, path, work)
    job.wait_until(lambda s: s["frames"]["complete"] >= 3 and all(n["presented_frame"] and n["swaps"] for n in s["nodes"]), 60,
                   "three frames and a frame on every node")

    # 1. Moving pose: the local rate at its target, the remote rate far below it.
    a, ta = job.status(), time.monotonic()
    local = job.lowest_local_rates(4)
    b, tb = job.status(), time.monotonic()
    remote = (b["frames"]["complete"] - a["frames"]["complete"]) / (tb - ta)
    print(f"moving head: local {', '.join(f'node {r} {v:.1f} Hz' for r, v in local.items())} (lowest of 4 reports); remote {remote:.1f} Hz", flush=True)
    for r, v in local.items():
        check(v >= 0.8 * RATE_HZ, f"node {r}: {v:.1f} Hz with the head moving, not about {RATE_HZ}")
    check(0.3 <= remote <= min(local.values()) / 4, f"remote {remote:.1f} Hz: not far below the local rate yet above nothing")
    for n, m in zip(a["nodes"], b["nodes"]):
        check(m["presented_frame"] > n["presented_frame"], f"node {n['rank']}: no new remote frame in {tb - ta:.1f} s")

    # 2. The server killed and started again.
    held_connects = job.status()["link"]["connects"]
    server.send_signal(signal.SIGKILL)
    server.wait(timeout=10)
    killed_at = time.monotonic()
    job.wait_until(lambda s: s["link"]["state"] != "up", 3, "the link seen down once the server was killed")
    down_seen = time.monotonic() - killed_at
    time.sleep(1.1)  # reports from after the kill
    a = job.status()
    for r, v in job.lowest_local_rates(2).items():
        check(v >= 0.8 * RATE_HZ, f"node {r}: {v:.1f} Hz with the server gone, not about {RATE_HZ}")
    b = job.status()  # 2 s on: at least one report of every node in between
    for n, m in zip(a["nodes"], b["nodes"]):
        check(m["swaps"] > n["swaps"] + RATE_HZ / 2, f"node {n['rank']}: {m['swaps'] - n['swaps']} swaps in 2 s with the server gone")
        check(m["presented_frame"] == n["presented_frame"], f"node {n['rank']}: frame {n['presented_frame']} -> {m['presented_frame']} with the server gone")
    held = {n["rank"]: n["presented_frame"] for n in b["nodes"]}
    server, _ = start_render_server(render_server, port=server_port)
    restarted_at = time.monotonic()
    job.wait_until(lambda s: s["link"]["state"] == "up" and s["link"]["connects"] > held_connects, 15, "the gateway connected to the new server")
    up_after = time.monotonic() - restarted_at
    job.wait_until(lambda s: all(n["presented_frame"] > held[n["rank"]] for n in s["nodes"]), 20, "new frames on every node after the restart")
    print(f"server killed: link seen down after {down_seen:.2f} s; the nodes kept their rate on frame(s) {sorted(set(held.values()))}; "
          f"link up {up_after:.2f} s after the restart, new frames on every node {time.monotonic() - restarted_at:.2f} s after it", flush=True)

    # 3. Each node stopped in turn for 2.5 s: the first, the middle, the last.
    pids = job.ranks()
    check(sorted(pids) == [0, 1, 2, 3], f"the job's ranks: {sorted(pids)}")
    for slow in (1, 2, 3):
        others = [r for r in (1, 2, 3) if r != slow]
        a = job.status()
        os.kill(pids[slow], signal.SIGSTOP)
        try:
            # A report of the others made 1.2 s or more into the stop covers a second of it.
            time.sleep(2.2)
            during = {n["rank"]: n["local_fps"] for n in job.status()["nodes"]}
            time.sleep(0.3)
        finally:
            os.kill(pids[slow], signal.SIGCONT)
        time.sleep(2.2)  # the stopped node's report after it is back
        b = job.status()
        for r in others:
            # One report, on a machine that runs everything: 60 % of the rate. What is tested is that they do
            # not wait a whole swap_timeout_ms at every tick for the stopped node (that would be 4 Hz).
            check(during[r] >= 0.6 * RATE_HZ, f"node {r}: {during[r]:.1f} Hz while node {slow} was stopped, not about {RATE_HZ}")
        before, after = a["nodes"][slow - 1], b["nodes"][slow - 1]
        dropped = after["frames_dropped"] - before["frames_dropped"]
        late = (after["late_swaps"] or 0) - (before["late_swaps"] or 0)
        held_back = b["frames"]["held_back"] - a["frames"]["held_back"]
        # The head moves: a request is due while the stopped node's queue is full, and held.
        check(held_back > 0, f"no request held back for stopped node {slow} ({b['frames']}, {after})")
        check(late > 0, f"no late swaps counted by stopped node {slow} ({after})")
        check(all(b["nodes"][r - 1]["frames_dropped"] == a["nodes"][r - 1]["frames_dropped"] for r in others),
              f"frames dropped for the nodes that kept up while node {slow} was stopped")
        held = {n["rank"]: n["presented_frame"] for n in b["nodes"]}
        job.wait_until(lambda s: all(n["presented_frame"] > held[n["rank"]] for n in s["nodes"]), 20,
                       f"new frames on every node after node {slow} is back")
        print(f"node {slow} stopped 2.5 s: nodes {others[0]} and {others[1]} swapped at {during[others[0]]:.0f}/{during[others[1]]:.0f} Hz "
              f"meanwhile; the gateway held its request back at {held_back} tick(s) and dropped {dropped} frame(s) for node {slow}, "
              f"which counted {late} late swap(s); new frames on every node afterwards", flush=True)

    time.sleep(1)
    code = job.stop()
    check(code == 0, f"hrr-launch exited {code}")

    logs = check_swap_agreement(problems, work, (1, 2, 3), 200)
    shown = sorted(set(logs[1].values()))
    check(len(shown) >= 8, f"only {len(shown)} remote frames shown over the whole run")
    print(f"{len(shown)} remote frames shown", flush=True)
finally:
    if job:
        job.stop()
    for p in (relay, server):
        stop_process(p)

test.verdict("faults: survived", job.log if job else ())
