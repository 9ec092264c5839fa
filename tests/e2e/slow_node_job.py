#!/usr/bin/env python3
"""A node slower than the remote, end to end: the render server, the gateway and three display nodes by
`hrr-launch --local` at 30 Hz, the head orbiting, so that the remote sends new frames at its own rate.
One node is kept slow for 8 s: it runs 5 ms in every 100 (SIGSTOP and SIGCONT), far slower than the
frames come. The screens must still show new frames all that time, every node the same one at every tick:
the slow node sets the pace of the frames, never stops them. (Before 2026-12-18 the nodes held one frame
for as long as one of them was slow: the gateway dropped other frames for each node, and the nodes never
again had one in common.) While the slow node's queue is full the gateway asks the remote for nothing (no
frame that no node could take: `frames.held_back` counts such holds), and frames already on their way then go
to no node (`frames_dropped` for the slow node, `frames_withheld` for the others).

usage: slow_node_job.py HRR-LAUNCH HRR-RENDER-SERVER"""
import os
import signal
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from job_test import JobTest  # noqa: E402
from job_checks import check_swap_agreement  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402

test = JobTest("hrr-slow-node-", 2, "slow_node_job.py HRR-LAUNCH HRR-RENDER-SERVER")
launcher, render_server = test.programs
RATE_HZ = 30
SLOW_S, RUN_MS, PERIOD_MS = 8.0, 5, 100
problems, check, work = test.problems, test.check, test.work

job = server = None
try:
    server, server_port = start_render_server(render_server)
    config = motorbike_wall_config(
        server_port, 3, 320,
        tracking={"source": "scripted", "head": [0, 1.2, 0.3], "script": {"path": "orbit", "period_s": 4, "radius_m": 0.3}},
        display={"rate_hz": RATE_HZ, "reprojection": "adaptive", "swap_log": "swaps-{rank}.csv"})
    job = ClusterJob(launcher, write_config(work, config), work)
    job.wait_until(lambda s: s["frames"]["complete"] >= 10 and all(n["presented_frame"] for n in s["nodes"]), 60,
                   "ten frames and a frame on every node")
    slow = job.ranks()[3]
    before = job.status()
    shown = set()
    end = time.monotonic() + SLOW_S
    next_sample = time.monotonic()
    try:
        while time.monotonic() < end:
            os.kill(slow, signal.SIGCONT)
            time.sleep(RUN_MS / 1000)
            os.kill(slow, signal.SIGSTOP)
            time.sleep((PERIOD_MS - RUN_MS) / 1000)
            if time.monotonic() >= next_sample:  # the frame node 1 shows, as it reports it (about once a second)
                shown.add(job.status()["nodes"][0]["presented_frame"])
                next_sample += 1.0
    finally:
        os.kill(slow, signal.SIGCONT)
    after = job.status()
    remote = after["frames"]["complete"] - before["frames"]["complete"]
    check(remote >= 8, f"the remote completed only {remote} frames in {SLOW_S:.0f} s: frames stood still")
    # Node 1 reports once a second: about 8 samples, each of them a newer frame where the frames move on.
    check(len(shown) >= 4, f"node 1 showed {sorted(shown)} in the {SLOW_S:.0f} s node 3 was slow: the frames stood still")
    withheld = sum(n["frames_withheld"] for n in after["nodes"]) - sum(n["frames_withheld"] for n in before["nodes"])
    dropped = after["nodes"][2]["frames_dropped"] - before["nodes"][2]["frames_dropped"]
    held = after["frames"]["held_back"] - before["frames"]["held_back"]
    # The slow node holds the gateway's requests back: the head moves, so one is due while its queue is full.
    check(held > 0, f"no request held back for the slow node: it kept up ({after['frames']}, {after['nodes'][2]})")
    job.wait_until(lambda s: all(n["presented_frame"] > after["frames"]["complete"] for n in s["nodes"]), 15,
                   "every node showing a frame newer than any while node 3 was slow")
    print(f"node 3 at {RUN_MS} ms in {PERIOD_MS} for {SLOW_S:.0f} s: the remote completed {remote} frames, node 1 showed "
          f"{len(shown)} different ones in its reports meanwhile; the gateway held its request back at {held} tick(s), {dropped} frames dropped for node 3, "
          f"{withheld} withheld from the others",
          flush=True)
    code = job.stop()
    check(code == 0, f"hrr-launch exited {code}")
    check_swap_agreement(problems, work, (1, 2, 3), 100)
finally:
    if job:
        job.stop()
    stop_process(server)

test.verdict("slow node: survived", job.log if job else ())
