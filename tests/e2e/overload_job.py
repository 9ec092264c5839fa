#!/usr/bin/env python3
"""Overload from the site's side, end to end: the render server, the gateway and two display nodes by
`hrr-launch --local`, tracking from JSON datagrams on UDP.

1. Tracking datagrams flood the gateway at 10 kHz for 3 s, one in five garbage: the gateway counts
   every datagram it read and drops the garbage, keeps following the head, and the nodes keep their
   rate. Its RSS, sampled every 50 ms of the flood after its first half second, has no slope: a leak
   of 100 bytes a datagram read would be about 60 MiB/min (check_no_leak at 2 MiB/min and 2.5 MiB).
2. 200 slow clients open connections to the status endpoint and send half a request line each
   (slowloris), four rounds of them: the gateway stays up, holds at most its 64 connections (a full
   endpoint closes the one that has waited longest for a request, so the operator's /status is still
   answered meanwhile), the nodes keep their rate, and once the slow clients are gone /status answers
   at once. Its RSS after each round, against the round: no slope (at most 256 KiB a round, 1.3 KiB a
   client: a leaked connection's buffers alone are 8 KiB). Under a sanitizer the RSS figures are printed,
   not judged (ASan's quarantine holds what was freed).

usage: overload_job.py HRR-LAUNCH HRR-RENDER-SERVER"""
import json
import os
import socket
import sys
import time
import urllib.request

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, front_wall, write_config  # noqa: E402
from job_test import JobTest  # noqa: E402
from job_checks import check_no_leak, theil_sen_slope, under_sanitizer  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402

test = JobTest("hrr-overload-", 2, "overload_job.py HRR-LAUNCH HRR-RENDER-SERVER")
launcher, render_server = test.programs
RATE_HZ = 30
problems, check, work = test.problems, test.check, test.work


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_of(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmRSS:"))


job = server = None
try:
    server, server_port = start_render_server(render_server)
    tracking_port = free_udp_port()
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{server_port}"},
        "views": {"layout": "screens"},
        "scene": {"to_room": [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1]},
        "tracking": {"source": "json", "bind": "127.0.0.1", "port": tracking_port, "head": [0, 1.2, 0.3]},
        "display": {"rate_hz": RATE_HZ},
        **front_wall(2, 192),
        "status": {"listen": "127.0.0.1:0"},
    }
    path = write_config(work, config)
    job = ClusterJob(launcher, path, work)
    job.wait_until(lambda s: s["frames"]["complete"] >= 1 and all(n["presented_frame"] for n in s["nodes"]), 60, "a frame on every node")
    gateway = job.ranks()[0]
    rss_before = rss_of(gateway)
    leaks_judged = not under_sanitizer(gateway)
    if not leaks_judged:
        print("the gateway runs under a sanitizer: its RSS is printed, not judged (its quarantine holds what was freed)", flush=True)
    rss_samples = []  # (s, bytes) of the gateway while it is loaded: a leak per datagram or per client is a slope
    loaded_from = time.monotonic()

    # 1. The tracking flood: 10 datagrams a millisecond for 3 s; every fifth is garbage.
    before = job.status()
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sent = garbage = 0
    start = time.monotonic()
    while time.monotonic() - start < 3.0:
        due = int((time.monotonic() - start) * 10000)
        while sent < due:
            if sent % 5 == 4:
                datagram, garbage = b'{"head": [1, 2, "x"]', garbage + 1
            else:
                x = 0.2 * ((sent % 1000) / 1000.0)
                datagram = json.dumps({"head": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, 1.2, 0.3, 1]}).encode()
            sender.sendto(datagram, ("127.0.0.1", tracking_port))
            sent += 1
        if not rss_samples or time.monotonic() - loaded_from - rss_samples[-1][0] >= 0.05:
            rss_samples.append((time.monotonic() - loaded_from, rss_of(gateway)))
        time.sleep(0.0005)
    flood_s = time.monotonic() - start
    flood_slope, flood_growth = check_no_leak(problems, "gateway during the flood", [p for p in rss_samples if p[0] >= 0.5],
                                              kib_per_min=2048, step_bytes=2.5 * 2**20, judged=leaks_judged)
    sender.sendto(json.dumps({"head": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.05, 1.2, 0.3, 1]}).encode(), ("127.0.0.1", tracking_port))
    time.sleep(0.5)
    after = job.status()
    read = after["tracking"]["datagrams"] - before["tracking"]["datagrams"]
    dropped = after["tracking"]["dropped"] - before["tracking"]["dropped"]
    print(f"tracking flood: {sent} datagrams in {flood_s:.2f} s ({sent / flood_s:.0f}/s, {garbage} garbage); the gateway read {read} "
          f"(the rest lost in the socket's buffer) and dropped {dropped} as invalid; its RSS slope {flood_slope:.0f} KiB/min over "
          f"{len(rss_samples)} samples ({flood_growth / 2**20:+.2f} MiB)", flush=True)
    check(read >= 0.2 * sent, f"the gateway read only {read} of {sent} datagrams")
    check(read <= sent + 1, f"the gateway counted {read} datagrams of {sent + 1} sent")
    check(dropped > 0 and abs(dropped - read / 5) <= 0.05 * read + 10, f"{dropped} dropped of {read} read: not the garbage (one in five)")
    check(after["link"]["state"] == "up" and after["frames"]["complete"] > before["frames"]["complete"], "no new frames for the moving head")
    rate = min(job.lowest_local_rates(2).values())
    check(rate >= 0.8 * RATE_HZ, f"local rate {rate:.1f} Hz after the flood")

    # 2. 200 slow clients, four rounds: each sends half a request line, then nothing.
    host, port = job.base[len("http://"):].rsplit(":", 1)
    rss_after_round = []
    for round_ in range(4):
        slow = []
        for _ in range(200):
            s = socket.create_connection((host, int(port)), timeout=5)
            try:
                s.sendall(b"GET /stat")
            except OSError:
                pass  # over its 64, the endpoint closes at once
            slow.append(s)
        time.sleep(1.0)
        if round_ == 0:
            rate = min(job.lowest_local_rates(2).values())
            check(rate >= 0.8 * RATE_HZ, f"local rate {rate:.1f} Hz with 200 slow clients at the status endpoint")
            with open(f"/proc/{gateway}/status") as f:
                threads = next(int(line.split()[1]) for line in f if line.startswith("Threads:"))
            fds = len(os.listdir(f"/proc/{gateway}/fd"))
        for s in slow:
            s.close()
        time.sleep(0.5)
        t0 = time.monotonic()
        with urllib.request.urlopen(job.base + "/status", timeout=5) as r:
            answered = r.status == 200
        answer_s = time.monotonic() - t0
        check(answered and answer_s < 1.0, f"/status after the slow clients of round {round_ + 1}: {answered}, {answer_s:.2f} s")
        rss_after_round.append(rss_of(gateway))
    rss_after = rss_after_round[-1]
    per_round = theil_sen_slope(list(enumerate(rss_after_round)))
    check(not leaks_judged or per_round <= 256 * 1024, f"the gateway's RSS grows {per_round / 1024:.0f} KiB a round of 200 slow clients: "
                                   f"{[round(r / 2**20, 2) for r in rss_after_round]} MiB")
    print(f"200 slow clients, 4 rounds: the gateway held {fds} fds and {threads} threads meanwhile, its local rate stayed {rate:.1f} Hz; "
          f"/status answered {answer_s * 1000:.0f} ms after they left; gateway RSS {rss_before / 2**20:.1f} MiB before, after each round "
          f"{', '.join(f'{r / 2**20:.1f}' for r in rss_after_round)} MiB: {per_round / 1024:+.0f} KiB a round", flush=True)
    check(fds < 64 + 48, f"the gateway held {fds} fds: more than its 64 status connections and its own")
    code = job.stop()
    check(code == 0, f"hrr-launch exited {code}")
finally:
    if job:
        job.stop()
    stop_process(server)

test.verdict("overload: survived", job.log if job else ())
