#!/usr/bin/env python3
"""Soak: the whole display cluster left running with trouble on a schedule, its processes watched.

hrr-render-server behind hrr-link-relay (50 Mbit/s, 30 ms RTT), the gateway and three display nodes by
`hrr-launch --local` at 30 Hz, the head orbiting. Every 30 s the relay cuts the link for 3 s (closed
and silent cuts in turn); every 45 s the config is rewritten with the other layout (screens /
cubemap1+4/4) and hrr-launch gets SIGHUP. Every 2 s: RSS, open file descriptors and threads of every
process (the server, the relay, each rank), and the queues between them from /status: the link's send
queue, the gateway's queue for each node, what each node's frame store holds. Every sample:
- fails when a queue is past its bound: the gateway's for a node over gateway.node_queue_frames + 1
  frames, a node's store over its node_queue_frames + 5 + the one shown + the one assembling + the decode thread's 3, the link's send queue
  over 1 MiB (the gateway sends requests and heartbeats only). Their sizes in bytes follow the layout,
  which the SIGHUPs change, so they are bounded and plotted rather than compared between fifths.
At the end:
- fails when any process leaks: its RSS against time after warm-up (the first fifth of the run, at
  least 20 s) grows faster than 256 KiB/min (a Theil–Sen fit) and by more than one huge page's step
  over the window (tests/support/job_checks.py, check_no_leak); a display node's frame store meets
  each layout's buffers the first time the SIGHUPs switch to it (90 s), so in runs under 5 minutes its
  step allowed is 4 MiB. The 10-minute run fails a leak of 0.8 MiB/min in any process; the 60 s run of
  ./run test resolves leaks above 3.1 MiB/min (5 MiB/min on the nodes); under a sanitizer the slopes
  are printed, not judged (ASan's quarantine holds what was freed);
- fails when open fds or threads grew: the median of the last fifth of the run against that of the
  second fifth (the first is warm-up), fds by more than 4, threads by more than 2;
- fails when the swap logs show two nodes presenting different frames at the same tick, when a node
  did not keep its rate, or when a complete frame was neither sent to a node nor counted dropped for it;
- reports the time from each cut's end to a new frame on every node (p50, max), and the frames
  lost across the cuts (cut off).
Writes soak.json and soak.png (every process's figures over time) to OUT.

usage: run_soak.py BIN_DIR OUT_DIR [--seconds 600]"""
import argparse
import json
import os
import shutil
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
from cluster_job import ClusterJob, front_wall, write_config  # noqa: E402
from job_checks import LEAK_STEP_BYTES, Problems, check_no_leak, first_presented_after, read_swap_logs, swap_agreement, under_sanitizer  # noqa: E402
from render_server import drain_in_background, start_render_server, stop_process  # noqa: E402

RATE_HZ = 30
CUT_EVERY_S, CUT_S, HUP_EVERY_S, SAMPLE_EVERY_S = 30, 3.0, 45, 2.0
NODE_QUEUE_FRAMES = 3                  # gateway.node_queue_frames, its default: the config leaves it out
STORE_FRAMES = 3 + 5 + 2 + 3           # the store's frames after the one on the screens (node_queue_frames + 5), that one, the one assembling; the decode thread's 2 waiting and 1
LINK_QUEUE_BYTES = 2**20


def queue_figures(status):
    """The queues between the processes, from one /status: {name: (frames or None, bytes)}."""
    q = {"link send": (None, status["link"]["queued_out_bytes"])}
    for n in status["nodes"]:
        q[f"gateway→node {n['rank']}"] = (n["queue"]["frames"], n["queue"]["bytes"])
        if n["held"] is not None:
            q[f"node {n['rank']} store"] = (n["held"]["frames"], n["held"]["bytes"])
    return q


def process_figures(pid):
    """(RSS bytes, open fds, threads) of a live process, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            fields = dict(line.split(":", 1) for line in f if ":" in line)
        return (int(fields["VmRSS"].split()[0]) * 1024, len(os.listdir(f"/proc/{pid}/fd")), int(fields["Threads"]))
    except (OSError, KeyError, ValueError):
        return None


def cluster_config(relay_port, layout):
    return {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{relay_port}", "reconnect_ms": [100, 400], "heartbeat_ms": 250, "timeout_ms": 1500},
        "views": {"layout": layout, "face_size": 256},
        "scene": {"to_room": [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1], "play_fps": 10},
        "tracking": {"source": "scripted", "head": [0, 1.2, 0.3], "script": {"path": "orbit", "period_s": 6, "radius_m": 0.3}},
        "display": {"rate_hz": RATE_HZ, "reprojection": "adaptive", "swap_log": "swaps-{rank}.csv", "link_indicator_s": 1},
        **front_wall(3, 192),
        "status": {"listen": "127.0.0.1:0"},
    }


def growth(series):
    """(median of the second fifth, median of the last fifth) of a list of samples."""
    n = len(series)
    fifth = max(1, n // 5)
    return statistics.median(series[fifth:2 * fifth] or series), statistics.median(series[-fifth:])


def plot(samples, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    for name in sorted({k for s in samples for k in s["processes"]}):
        t = [s["t"] for s in samples if name in s["processes"]]
        for ax, i, scale in zip(axes, range(3), (1 / 2**20, 1, 1)):
            ax.plot(t, [s["processes"][name][i] * scale for s in samples if name in s["processes"]], label=name)
    for name in sorted({k for s in samples for k in s["queues"]}):
        t = [s["t"] for s in samples if name in s["queues"]]
        axes[3].plot(t, [s["queues"][name][1] / 2**20 for s in samples if name in s["queues"]], label=name)
    axes[3].legend(fontsize=7, ncol=4)
    for ax, label in zip(axes, ("RSS (MiB)", "open fds", "threads", "queued (MiB)")):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    axes[0].set_title(f"soak: link cut every {CUT_EVERY_S} s for {CUT_S:g} s, SIGHUP with a new layout every {HUP_EVERY_S} s")
    axes[3].set_xlabel("s")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("bin_dir")
    parser.add_argument("out_dir")
    parser.add_argument("--seconds", type=float, default=600)
    args = parser.parse_args()
    bin_dir = os.path.abspath(args.bin_dir)
    os.makedirs(args.out_dir, exist_ok=True)
    print(f"soak: {args.seconds:g} s; a link cut every {CUT_EVERY_S} s, a SIGHUP every {HUP_EVERY_S} s; figures every {SAMPLE_EVERY_S:g} s", flush=True)
    problems = Problems()
    work = tempfile.mkdtemp(prefix="hrr-soak-")
    job = server = relay = None
    samples, recoveries = [], []
    try:
        server, server_port = start_render_server(os.path.join(bin_dir, "hrr-render-server"))
        relay = subprocess.Popen([os.path.join(bin_dir, "hrr-link-relay"), "--listen", "127.0.0.1:0", "--connect", f"127.0.0.1:{server_port}",
                                  "--delay-ms", "15", "--rate-mbit", "50", "--cut-ms", str(int(CUT_S * 1000))],
                                 stderr=subprocess.PIPE, text=True)
        match = re.search(r"relay listening on [^ ]*:(\d+)", relay.stderr.readline())
        if not match:
            raise SystemExit("the relay did not start")
        drain_in_background(relay.stderr)
        relay_port = int(match.group(1))
        layouts = ["screens", "cubemap1+4/4"]
        path = write_config(work, cluster_config(relay_port, layouts[0]))
        job = ClusterJob(os.path.join(bin_dir, "hrr-launch"), path, work)
        job.wait_until(lambda s: s["frames"]["complete"] >= 3 and all(n["presented_frame"] for n in s["nodes"]), 60, "frames on every node")
        start = time.monotonic()
        next_cut, next_hup, next_sample, cuts, hups = start + CUT_EVERY_S, start + HUP_EVERY_S, start, 0, 0
        pending = None  # (cut ends at, wall clock ns; connects before it)
        back = []  # (cut ended at, frames received when the link came back)
        lowest_fps = {}
        while time.monotonic() - start < args.seconds:
            now = time.monotonic()
            status = job.status()
            for n in status["nodes"]:
                if n["local_fps"] is not None and now - start > 5:
                    lowest_fps[n["rank"]] = min(lowest_fps.get(n["rank"], 1e9), n["local_fps"])
            if pending and status["link"]["connects"] > pending[1]:
                # The link is back: frames numbered above those received by now are new. When every node
                # first showed one is read from the swap logs at the end (the nodes report once a second).
                back.append((pending[0], status["frames"]["received"]))
                pending = None
            if now >= next_cut:
                relay.send_signal(signal.SIGUSR1 if cuts % 2 == 0 else signal.SIGUSR2)
                # Recovered once the link is back and every node shows a frame begun after that: one numbered
                # above every frame the gateway had received by then (it numbers them in order).
                pending = (time.time_ns() + int(CUT_S * 1e9), status["link"]["connects"])
                cuts += 1
                next_cut += CUT_EVERY_S
            if now >= next_hup:
                hups += 1
                write_config(work, cluster_config(relay_port, layouts[hups % 2]))
                job.process.send_signal(signal.SIGHUP)
                next_hup += HUP_EVERY_S
            if now >= next_sample:
                procs = {"render-server": server.pid, "relay": relay.pid}
                ranks = job.ranks()
                problems.check(sorted(ranks) == [0, 1, 2, 3], f"ranks {sorted(ranks)} at {now - start:.0f} s, not 0 to 3")
                procs.update({("gateway" if r == 0 else f"node {r}"): pid for r, pid in ranks.items()})
                figures = {name: process_figures(pid) for name, pid in procs.items()}
                for name, f in figures.items():
                    problems.check(f is not None, f"{name} is gone at {now - start:.0f} s")
                queues = queue_figures(status)
                for name, (frames, size) in queues.items():
                    bound = STORE_FRAMES if name.endswith("store") else NODE_QUEUE_FRAMES + 1
                    problems.check(frames is None or frames <= bound, f"{name}: {frames} frames queued at {now - start:.0f} s, over {bound}")
                    problems.check(frames is not None or size <= LINK_QUEUE_BYTES, f"{name}: {size} bytes queued at {now - start:.0f} s")
                samples.append({"t": now - start, "processes": {k: v for k, v in figures.items() if v}, "queues": queues})
                next_sample += SAMPLE_EVERY_S
            time.sleep(0.2)
        end = job.status()
        end_pids = {("gateway" if r == 0 else f"node {r}"): pid for r, pid in job.ranks().items()}  # before the job stops
        # Nothing lost unaccounted: every complete frame went to each node (its mark handed to MPI) or was
        # dropped for it whole (its queue full) or withheld (another node's was: every node gets the same
        # frames), but for the few still queued (gateway.node_queue_frames, 3) as the run ends.
        for n in end["nodes"]:
            unaccounted = end["frames"]["complete"] - n["frames_sent"] - n["frames_dropped"] - n["frames_withheld"]
            problems.check(0 <= unaccounted <= 4, f"node {n['rank']}: {end['frames']['complete']} frames complete, {n['frames_sent']} sent, "
                                                  f"{n['frames_dropped']} dropped, {n['frames_withheld']} withheld: {unaccounted} unaccounted for")
        code = job.stop()
        problems.check(code == 0, f"hrr-launch exited {code}")

        report = {"seconds": args.seconds, "cuts": cuts, "sighups": hups, "samples": samples, "recoveries_s": recoveries,
                  "frames": end["frames"], "connects": end["link"]["connects"], "lowest_local_fps": lowest_fps,
                  "dropped": {n["rank"]: n["frames_dropped"] for n in end["nodes"]}}
        rows = []
        warm_up_s = max(20.0, args.seconds / 5)
        leaks = {}
        leaks_judged = not under_sanitizer(end_pids.get("gateway", 0))
        if not leaks_judged:
            print("the job runs under a sanitizer: RSS slopes are printed, not judged (its quarantine holds what was freed)", flush=True)
        for name in sorted(samples[-1]["processes"]):
            series = [s["processes"][name] for s in samples if name in s["processes"]]
            (rss0, fd0, th0), (rss1, fd1, th1) = [tuple(growth([x[i] for x in series])[k] for i in range(3)) for k in (0, 1)]
            rows.append((name, rss0, rss1, fd0, fd1, th0, th1))
            step = 4 * 2**20 if name.startswith("node") and args.seconds < 300 else LEAK_STEP_BYTES
            slope, grown = check_no_leak(problems, name, [(s["t"], s["processes"][name][0]) for s in samples
                                                          if name in s["processes"] and s["t"] >= warm_up_s], step_bytes=step,
                                                         judged=leaks_judged)
            leaks[name] = {"kib_per_min": slope, "grown_bytes": grown, "step_allowed_bytes": step, "from_s": warm_up_s}
            problems.check(fd1 - fd0 <= 4, f"{name}: open fds grew {fd0} -> {fd1}")
            problems.check(th1 - th0 <= 2, f"{name}: threads grew {th0} -> {th1}")
        report["queues_max"] = {name: [max((s["queues"][name][i] or 0) for s in samples if name in s["queues"]) for i in (0, 1)]
                                for name in sorted({k for s in samples for k in s["queues"]})}
        report["growth"] = [dict(zip(("process", "rss_from", "rss_to", "fds_from", "fds_to", "threads_from", "threads_to"), r)) for r in rows]
        report["rss_slope"] = leaks
        for cut_end_ns, received in back:
            first = first_presented_after(work, (1, 2, 3), received)
            if all(first.values()):
                recoveries.append((max(first.values()) - cut_end_ns) / 1e9)
        report["recoveries_s"] = recoveries
        problems.check(cuts >= 1 and len(recoveries) >= cuts - (1 if pending else 0),
                       f"{cuts} cuts, new frames after only {len(recoveries)} of them")
        problems.check(end["link"]["connects"] >= 1 + cuts - (1 if pending else 0), f"{end['link']['connects']} connects for {cuts} cuts")
        for rank, fps in lowest_fps.items():
            # Reports fall once a second: one covering a cut or a SIGHUP may hold a tick or two less.
            problems.check(fps >= 0.8 * RATE_HZ, f"node {rank}: local rate down to {fps:.1f} Hz")
        shared, differ = swap_agreement(read_swap_logs(work, (1, 2, 3)))
        report["swap_ticks_compared"], report["swap_ticks_differing"] = len(shared), len(differ)
        problems.check(not differ, f"{len(differ)} of {len(shared)} ticks show different frames on different nodes")
        with open(os.path.join(args.out_dir, "soak.json"), "w") as f:
            json.dump(report, f, indent=1)
        plot(samples, os.path.join(args.out_dir, "soak.png"))

        print("| process | RSS MiB (2nd fifth → last fifth) | RSS slope KiB/min (grown MiB) | open fds | threads |\n|---|---|---|---|---|")
        for name, rss0, rss1, fd0, fd1, th0, th1 in rows:
            print(f"| {name} | {rss0 / 2**20:.1f} → {rss1 / 2**20:.1f} | {leaks[name]['kib_per_min']:.0f} ({leaks[name]['grown_bytes'] / 2**20:.1f}) "
                  f"| {fd0:g} → {fd1:g} | {th0:g} → {th1:g} |")
        print("| queue | most frames | most MiB |\n|---|---|---|")
        for name, (frames, size) in report["queues_max"].items():
            print(f"| {name} | {frames if not name.startswith('link') else '—'} | {size / 2**20:.2f} |")
        rec = sorted(recoveries)
        print(f"soak: {args.seconds:g} s, {cuts} link cuts, {hups} SIGHUPs, {end['link']['connects']} connects; "
              f"{end['frames']['complete']} frames complete, {end['frames']['cut_off']} cut off by the cuts; "
              f"a new frame on every node {statistics.median(rec) if rec else float('nan'):.2f} s (p50), {max(rec) if rec else float('nan'):.2f} s (max) "
              f"after a cut ended; lowest local rate {min(lowest_fps.values()):.1f} Hz; {len(shared)} ticks compared across nodes", flush=True)
    finally:
        if job:
            job.stop()
        for p in (relay, server):
            stop_process(p)
    if problems.found:
        print(f"work directory kept: {work}", flush=True)
    else:
        shutil.rmtree(work, ignore_errors=True)
    problems.verdict("soak: nothing grew, nothing shown wrong", job.log if job else ())


if __name__ == "__main__":
    main()
