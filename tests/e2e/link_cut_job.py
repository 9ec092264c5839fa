#!/usr/bin/env python3
"""A real link's trouble, end to end: the render server behind hrr-link-relay (15 ms each way), the
gateway and two display nodes by `hrr-launch --local`, the head moving. The relay cuts the link for
3 s, twice: first closing the connection (seen at once), then silently (a dead route: only the
gateway's heartbeat timeout, remote.timeout_ms = 1.5 s, can notice). While it is cut every node keeps
its local rate on the last complete frame; then the gateway reconnects and every node shows new frames. Throughout, every swap of every node shows
the same remote frame as the other node's swap of that tick (the swap logs, CONFIG.md §5).

usage: link_cut_job.py HRR-LAUNCH HRR-RENDER-SERVER HRR-LINK-RELAY"""
import json
import os
import signal
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob  # noqa: E402
from job_test import JobTest  # noqa: E402
from job_checks import read_swap_logs, swap_agreement  # noqa: E402
from render_server import start_link_relay, start_render_server, stop_process  # noqa: E402

test = JobTest("hrr-cut-", 3, "link_cut_job.py HRR-LAUNCH HRR-RENDER-SERVER HRR-LINK-RELAY")
launcher, render_server, relay_binary = test.programs
problems, check, work = test.problems, test.check, test.work


job = server = relay = None
try:
    server, server_port = start_render_server(render_server)
    relay, relay_port = start_link_relay(relay_binary, server_port, "--delay-ms", "15", "--cut-ms", "3000")
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{relay_port}", "reconnect_ms": [100, 400], "heartbeat_ms": 250,
                   "timeout_ms": 1500},
        "views": {"layout": "screens", "scale": 0.25},
        "scene": {"to_room": [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1]},
        "tracking": {"source": "scripted", "head": [0, 1.4, 0.2], "script": {"path": "sway", "period_s": 3, "radius_m": 0.2}},
        "display": {"rate_hz": 30, "reprojection": "adaptive", "swap_log": "swaps-{rank}.csv", "link_indicator_s": 1},
        "nodes": [{"rank": 1}, {"rank": 2}],
        "screens": [
            {"name": "left", "node": 1, "size": [320, 320], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [0, 0, -1.5], "top_left": [-1.5, 1.5, -1.5]},
            {"name": "right", "node": 2, "size": [320, 320], "bottom_left": [0, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [0, 1.5, -1.5]},
        ],
        "status": {"listen": "127.0.0.1:0"},
    }
    path = os.path.join(work, "cluster.json")
    with open(path, "w") as f:
        json.dump(config, f)
    job = ClusterJob(launcher, path, work)
    up = job.wait_until(lambda s: s["frames"]["complete"] >= 10 and s["link"]["rtt_ms"] is not None and all(n["presented_frame"] for n in s["nodes"]),
                        60, "ten frames, an RTT and a frame on every node")
    rtt = job.wait_until(lambda s: s["link"]["rtt_ms"] >= 30, 10, "the relay's 30 ms in the RTT")["link"]["rtt_ms"]
    print(f"link up through the relay: RTT {rtt:.1f} ms (30 ms of it the relay's)", flush=True)

    for cut_signal, kind, connects in ((signal.SIGUSR1, "closed", 2), (signal.SIGUSR2, "silent", 3)):
        relay.send_signal(cut_signal)
        cut_at = time.monotonic()
        job.wait_until(lambda s: s["link"]["state"] != "up", 3, f"the link seen down once the relay cut it ({kind})")
        down_seen = time.monotonic() - cut_at
        if kind == "closed":
            check(down_seen < 1.0, f"a closed connection seen down only after {down_seen:.2f} s")
        else:  # only the heartbeat timeout (1.5 s of nothing received) can tell
            check(1.0 <= down_seen <= 2.8, f"a silent link seen down after {down_seen:.2f} s, not about remote.timeout_ms (1.5 s)")
        if kind == "closed":  # the nodes report once a second: figures from after the cut, over a second of it
            # 1.5 s apart, so that every node has reported at least once in between (about once a second),
            # and both well inside the 3 s cut.
            time.sleep(max(0.0, 1.05 - (time.monotonic() - cut_at)))
            a = job.status()
            time.sleep(1.5)
            b = job.status()
            for n, m in zip(a["nodes"], b["nodes"]):
                check(m["swaps"] - n["swaps"] >= 20, f"node {n['rank']}: {m['swaps'] - n['swaps']} swaps in 1.5 s with the link cut (30 Hz)")
                check(m["local_fps"] >= 24, f"node {n['rank']}: {m['local_fps']:.1f} Hz with the link cut, not about 30")
                check(m["presented_frame"] == n["presented_frame"], f"node {n['rank']}: frame {n['presented_frame']} -> {m['presented_frame']} with the link cut")
        held = {n["rank"]: n["presented_frame"] for n in job.status()["nodes"]}
        back = job.wait_until(lambda s: s["link"]["connects"] >= connects and s["link"]["state"] == "up", 10, f"the link up again ({kind})")
        up_at = time.monotonic()
        job.wait_until(lambda s: all(n["presented_frame"] > held[n["rank"]] for n in s["nodes"]), 20, "new frames on every node")
        recovered = time.monotonic() - cut_at - 3.0
        print(f"cut ({kind}): seen down after {down_seen:.2f} s; the nodes kept their rate on the last frame; link up again "
              f"{up_at - cut_at - 3.0:+.2f} s after the cut ended, new frames on every node {recovered:+.2f} s after it", flush=True)
        check(back["link"]["connects"] == connects, f"connects {back['link']['connects']}, not {connects}")
    time.sleep(1)
    code = job.stop()
    check(code == 0, f"hrr-launch exited {code}")

    # Every tick that both nodes swapped shows the same frame on both.
    logs = read_swap_logs(work, (1, 2))
    common, differ = swap_agreement(logs)
    check(len(common) >= 100, f"only {len(common)} ticks swapped by both nodes")
    check(not differ, f"{len(differ)} of {len(common)} ticks show different frames on the two nodes (first: tick {differ[:1]})")
    frames = sorted(set(logs[1].values()))
    print(f"swap logs: {len(common)} ticks swapped by both, the same frame at every one ({len(frames)} frames shown)", flush=True)
finally:
    if job:
        job.stop()
    for p in (relay, server):
        stop_process(p)

test.verdict("link cut: survived", job.log if job else ())
