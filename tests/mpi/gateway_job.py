#!/usr/bin/env python3
"""The gateway as CONFIG.md §1 starts it: `mpirun -n 1 hrr-gateway --config F : -n 2 NODE`,
against hrr-render-server on loopback. Frames reach both nodes whole; SIGTERM to
rank 0 says BYE to the remote and stop to every node, and mpirun exits 0 within 5 s.

usage: gateway_job.py MPIRUN HRR-GATEWAY HRR-RENDER-SERVER RECORDING-NODE"""
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

mpirun, gateway, render_server, node = sys.argv[1:5]


def start_server():
    server = subprocess.Popen([render_server, "--listen", "127.0.0.1:0", "--threads", "1"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = server.stderr.readline()
        match = re.search(r"listening on [^ ]*:(\d+)", line)
        if match:
            return server, int(match.group(1))
    raise SystemExit("the render server did not start")


def children_named(parent, name):
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{pid}/comm") as f:
                comm = f.read().strip()
        except OSError:
            continue
        if int(fields[1]) == parent and comm == name[:15]:
            found.append(int(pid))
    return found


def main():
    server, port = start_server()
    work = tempfile.mkdtemp(prefix="hrr-gateway-job-")
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{port}", "reconnect_ms": [50, 500]},
        "views": {"layout": "screens", "scale": 0.1},
        "tracking": {"source": "scripted", "script": {"path": "sway", "period_s": 2, "radius_m": 0.2}},
        "display": {"rate_hz": 30},
        "nodes": [{"rank": 1}, {"rank": 2}],
        "screens": [
            {"name": "left", "node": 1, "size": [800, 800], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [0, 0, -1.5], "top_left": [-1.5, 3, -1.5]},
            {"name": "right", "node": 2, "size": [800, 800], "bottom_left": [0, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [0, 3, -1.5]},
        ],
        "status": {"listen": "127.0.0.1:0"},
    }
    path = os.path.join(work, "cluster.json")
    with open(path, "w") as f:
        json.dump(config, f)
    job = subprocess.Popen([mpirun, "--allow-run-as-root", "--oversubscribe", "-n", "1", gateway, "--config", path, ":", "-n", "2", node],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(4)  # frames flow while the head sways
        ranks = children_named(job.pid, "hrr-gateway")
        if not ranks:
            raise SystemExit("no hrr-gateway process under mpirun")
        os.kill(ranks[0], signal.SIGTERM)
        start = time.monotonic()
        out, _ = job.communicate(timeout=15)
        took = time.monotonic() - start
        print(out)
        if job.returncode != 0:
            raise SystemExit(f"mpirun exited {job.returncode}")
        if took > 5:
            raise SystemExit(f"the job took {took:.1f} s to stop (5 s at most)")
        for rank in (1, 2):
            match = re.search(rf"node {rank}: frames (\d+) whole (\d+) ticks (\d+) errors 0 stopped 1", out)
            if not match or int(match.group(1)) < 2:
                raise SystemExit(f"node {rank} did not get frames: {match.group(0) if match else 'no summary'}")
        if "BYE" not in server_log(server):
            raise SystemExit("the render server did not hear BYE")
        print(f"gateway job: frames reached both nodes whole; stopped in {took:.2f} s; mpirun exited 0")
    finally:
        if job.poll() is None:
            job.kill()
        server.terminate()
        server.wait()


def server_log(server):
    server.terminate()
    try:
        _, err = server.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        server.kill()
        _, err = server.communicate()
    return err


if __name__ == "__main__":
    main()
