#!/usr/bin/env python3
"""A display node killed outright (SIGKILL), end to end: the render server, the gateway and three
display nodes by `hrr-launch --local`, the head orbiting.

Open MPI (Debian's 4.1, without ULFM) cannot go on without a rank: once one dies, no collective of
its communicators can complete, so the swap barrier of every other node would hang. The job must
therefore stop, cleanly and at once, and say why, so that systemd (Restart=on-failure) starts it
again. The checks:
1. hrr-launch exits within 15 s of the kill, with a failure status (mpirun's, 128 + 9), and its log
   names the rank that died and how.
2. Every other rank has ended by then: none is left holding the display or the link.
3. The gateway stopped in order: it logged its stop, and the render server saw the link end with BYE,
   not cut off.
4. Until the kill, the surviving nodes showed the same frame at every tick they both swapped.
5. The same config started again (what systemd does) is served by the same render server: frames
   reach every node.

usage: killed_node_job.py HRR-LAUNCH HRR-RENDER-SERVER"""
import os
import signal
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from job_test import JobTest  # noqa: E402
from job_checks import read_swap_logs, swap_agreement  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402

test = JobTest("hrr-killed-", 2, "killed_node_job.py HRR-LAUNCH HRR-RENDER-SERVER")
launcher, render_server = test.programs
KILLED = 2
problems, check, work = test.problems, test.check, test.work


def process_state(pid):
    """The process's state letter (Z: ended, not yet reaped), None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def server_lines(server):
    return list(server.drained[1])


job = again = server = None
try:
    server, server_port = start_render_server(render_server)
    config = motorbike_wall_config(
        server_port, 3, 192,
        tracking={"source": "scripted", "head": [0, 1.2, 0.3], "script": {"path": "orbit", "period_s": 4, "radius_m": 0.3}},
        display={"rate_hz": 30, "swap_log": "swaps-{rank}.csv"})
    path = write_config(work, config)
    job = ClusterJob(launcher, path, work)
    job.wait_until(lambda s: s["frames"]["complete"] >= 3 and all(n["presented_frame"] for n in s["nodes"]), 60, "frames on every node")
    time.sleep(1.0)
    ranks = job.ranks()
    check(sorted(ranks) == [0, 1, 2, 3], f"ranks {sorted(ranks)}, not 0 to 3")
    server_lines_before = len(server_lines(server))

    killed_at = time.monotonic()
    os.kill(ranks[KILLED], signal.SIGKILL)
    try:
        code = job.process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        code = None
    ended_s = time.monotonic() - killed_at
    # 1. Ended, with a failure status, saying why.
    check(code is not None, "hrr-launch had not ended 15 s after a node was killed")
    check(code is not None and code != 0, f"hrr-launch exited {code}: a job that lost a node is a failure (systemd restarts it)")
    time.sleep(0.5)  # the pump has the last lines
    log = "".join(job.log)
    check(f"rank {KILLED}" in log and "signal 9" in log, "the job's log does not name the killed rank and its signal")
    # 2. No rank left behind (mpirun's ended children may still await their reaping).
    deadline = time.monotonic() + 10
    alive = {}
    while time.monotonic() < deadline:
        alive = {r: s for r, pid in ranks.items() if (s := process_state(pid)) not in (None, "Z")}
        if not alive:
            break
        time.sleep(0.1)
    check(not alive, f"ranks still running after hrr-launch ended: {alive}")
    # 3. The gateway stopped in order.
    check("signal 15: stopping" in log, "the gateway did not log its stop")
    time.sleep(0.5)
    said = "".join(server_lines(server)[server_lines_before:])
    check("peer said BYE" in said, "the render server did not see the link end with BYE:\n" + said[-2000:])
    # 4. Consistent until the kill.
    survivors = [r for r in (1, 2, 3) if r != KILLED]
    shared, differ = swap_agreement(read_swap_logs(work, survivors))
    check(len(shared) > 30, f"only {len(shared)} ticks swapped by both surviving nodes")
    check(not differ, f"{len(differ)} of {len(shared)} ticks show different frames on the surviving nodes")
    print(f"killed rank {KILLED}: hrr-launch exited {code} after {ended_s:.2f} s; every rank gone; "
          f"{len(shared)} ticks agreed on the surviving nodes before", flush=True)

    # 5. Started again, as systemd would: the render server serves the new job.
    restarted_at = time.monotonic()
    again = ClusterJob(launcher, path, work)
    again.wait_until(lambda s: s["frames"]["complete"] >= 1 and all(n["presented_frame"] for n in s["nodes"]), 60,
                     "frames on every node after the restart")
    print(f"started again: frames on every node {time.monotonic() - restarted_at:.2f} s after the start", flush=True)
    check(again.stop() == 0, "the restarted job did not stop cleanly")
finally:
    for j in (job, again):
        if j:
            j.stop()
    stop_process(server)
test.verdict("a killed display node: the job reported it and stopped cleanly, and started again", job.log if job else ())
