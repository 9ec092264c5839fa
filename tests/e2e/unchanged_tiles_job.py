#!/usr/bin/env python3
"""A still head over an animated scene, end to end: the render server, the gateway and three display
nodes by `hrr-launch --local` at 30 Hz, the remote stepping the motorbike's timesteps (`scene.play_fps`)
with `codecs.leave_out` at its default, so that most tiles of every frame come as UNCHANGED (only the
wheels turn), over hrr-link-relay with 50 ms each way. One node is stopped (SIGSTOP) for 2.5 s: once
its gateway queue is full the gateway asks for no more frames, and those asked for before, on their way
over the 100 ms round trip, go to no node, so the frame it gets next marks UNCHANGED tiles of frames it
never had. That frame keeps the pixels of the last frame the nodes got (its views say which), the tiles
the frames between changed coming as their last content (`tiles_resent`, none where they changed nothing
that the frame after kept), and afterwards every node, the stopped one included, shows new frames
again: no node refuses frame after frame and holds the others back for good.
The swap logs show the same remote frame on every node at every tick several of them swapped.

usage: unchanged_tiles_job.py HRR-LAUNCH HRR-RENDER-SERVER HRR-LINK-RELAY"""
import os
import signal
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import MOTORBIKE_BEFORE_THE_WALL, ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from job_test import JobTest  # noqa: E402
from job_checks import check_swap_agreement  # noqa: E402
from render_server import start_link_relay, start_render_server, stop_process  # noqa: E402

test = JobTest("hrr-unchanged-", 3, "unchanged_tiles_job.py HRR-LAUNCH HRR-RENDER-SERVER HRR-LINK-RELAY")
launcher, render_server, relay_binary = test.programs
RATE_HZ = 30
problems, check, work = test.problems, test.check, test.work

job = server = relay = None
try:
    server, server_port = start_render_server(render_server)
    relay, relay_port = start_link_relay(relay_binary, server_port, "--delay-ms", "50")
    config = motorbike_wall_config(
        relay_port, 3, 320,
        codecs={"tile_size": 64},  # 25 tiles a screen: the wheels' few change, the rest are UNCHANGED or background
        # A timestep a tick, three requests in flight over the relay's round trip: when the stopped node's queue
        # is full, frames asked for before it was are on their way, and go to no node.
        scene={"to_room": MOTORBIKE_BEFORE_THE_WALL, "play_fps": 30},
        tracking={"source": "static", "head": [0, 1.2, 0.3]},
        gateway={"node_queue_frames": 2},
        display={"rate_hz": RATE_HZ, "reprojection": "adaptive", "swap_log": "swaps-{rank}.csv"})
    config["remote"]["heartbeat_ms"] = 250
    config["remote"]["requests_in_flight"] = 3
    job = ClusterJob(launcher, write_config(work, config), work)
    job.wait_until(lambda s: s["frames"]["complete"] >= 4 and all(n["presented_frame"] for n in s["nodes"]), 60,
                   "four frames and a frame on every node")
    a = job.status()
    time.sleep(2.2)  # the nodes report once a second
    b = job.status()
    # Background and UNCHANGED tiles alike (the still walls of the motorbike's scene are UNCHANGED frame after frame).
    check(b["tiles"]["left_out"] > a["tiles"]["left_out"], "no tile left out: neither background nor UNCHANGED tiles came")
    for n, m in zip(a["nodes"], b["nodes"]):
        check(m["presented_frame"] > n["presented_frame"], f"node {n['rank']}: no new remote frame in 2 s of a playing scene")

    pids = job.ranks()
    stopped = pids[3]
    os.kill(stopped, signal.SIGSTOP)
    try:
        time.sleep(2.5)
    finally:
        os.kill(stopped, signal.SIGCONT)
    resumed = time.monotonic()
    newest = job.status()["frames"]["complete"]  # the gateway's numbers, which presented_frame counts in
    job.wait_until(lambda s: all(n["presented_frame"] > newest for n in s["nodes"]), 15,
                   f"every node showing a frame newer than {newest}, the newest when the stopped node was back")
    again = time.monotonic() - resumed
    c = job.status()
    node3 = c["nodes"][2]
    check(node3["frames_dropped"] > b["nodes"][2]["frames_dropped"], f"no frame dropped for the stopped node: the test did not make it lose one ({node3})")
    held = c["frames"]["held_back"] - b["frames"]["held_back"]
    check(held > 0, f"the gateway held no request back while the stopped node's queue was full ({c['frames']})")
    print(f"node 3 stopped 2.5 s: the gateway held its request back at {held} tick(s), dropped {node3['frames_dropped'] - b['nodes'][2]['frames_dropped']} "
          f"frame(s) on their way for it and resent {node3['tiles_resent']} UNCHANGED tile(s) as content (all nodes: "
          f"{sum(n['tiles_resent'] for n in c['nodes'])}); new frames on every node "
          f"{again:.2f} s after it was back", flush=True)

    time.sleep(1)
    code = job.stop()
    check(code == 0, f"hrr-launch exited {code}")
    check_swap_agreement(problems, work, (1, 2, 3), 100)
finally:
    if job:
        job.stop()
    stop_process(relay)
    stop_process(server)

test.verdict("unchanged tiles: survived", job.log if job else ())
