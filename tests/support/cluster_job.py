"""The display cluster's job as a test starts it: `hrr-launch --local` in a working directory of its
own, its log pumped in the background, the status page's address read from it, and a stop that
never leaves a rank behind."""
import json
import os
import re
import signal
import subprocess
import threading
import time
import urllib.request


def front_wall(count, size):
    """`screens` (CONFIG.md §2) and `nodes` for `count` screens of size×size pixels side by side across a
    3 m wide, 1.5 m high front wall 1.5 m ahead, one node each, left to right."""
    names = {1: ["front"], 2: ["left", "right"], 3: ["left", "middle", "right"]}[count]
    edges = [-1.5 + 3.0 * i / count for i in range(count + 1)]
    screens = [{"name": name, "node": i + 1, "size": [size, size], "bottom_left": [edges[i], 0, -1.5], "bottom_right": [edges[i + 1], 0, -1.5],
                "top_left": [edges[i], 1.5, -1.5]} for i, name in enumerate(names)]
    return {"nodes": [{"rank": i + 1} for i in range(count)], "screens": screens}


# scene.to_room that puts the render server's motorbike before front_wall()'s screens, seen from a head at [0, 1.2, 0.3].
MOTORBIKE_BEFORE_THE_WALL = [0.8, 0, 0, 0, 0, 0, -0.8, 0, 0, 0.8, 0, 0, -0.58, 0.1, -2.2, 1]


def motorbike_wall_config(server_port, count, size, **sections):
    """A job's config: the render server on `server_port` (loopback), its motorbike before front_wall(count, size),
    the `screens` layout, the status page on a port of the kernel's choice; `sections` add or replace top-level ones."""
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{server_port}", "reconnect_ms": [100, 400]},
        "views": {"layout": "screens"},
        "scene": {"to_room": MOTORBIKE_BEFORE_THE_WALL},
        **front_wall(count, size),
        "status": {"listen": "127.0.0.1:0"},
    }
    config.update(sections)
    return config


def write_config(work, config, name="cluster.json"):
    """The config as a file in `work`, replaced whole (a SIGHUP never reads half of it); its path."""
    path = os.path.join(work, name)
    with open(path + ".new", "w") as f:
        json.dump(config, f)
    os.replace(path + ".new", path)
    return path


class ClusterJob:
    def __init__(self, launcher, config_path, work, env=None, timeout=60, wrapper=()):
        """`wrapper`: a command that execs hrr-launch's command line given after it (a sandbox), so that
        the process the job signals is hrr-launch itself."""
        self.process = subprocess.Popen([*wrapper, launcher, "--config", config_path, "--local"], cwd=work, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.PIPE, text=True, env=env)
        self.log = []
        self.base = None
        ready = threading.Event()

        def pump():
            for line in self.process.stderr:
                self.log.append(line)
                match = re.search(r"status page on (http://[^ /]+)/", line)
                if match and not ready.is_set():
                    self.base = match.group(1)
                    ready.set()
            ready.set()

        threading.Thread(target=pump, daemon=True).start()
        if not ready.wait(timeout) or self.base is None:
            self.stop()
            raise SystemExit("the gateway did not say where its status page is:\n" + "".join(self.log[-30:]))

    def ranks(self):
        """{world rank: pid} of the job's processes (mpirun's children carry OMPI_COMM_WORLD_RANK)."""
        children = {}
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                try:
                    with open(f"/proc/{entry}/stat") as f:
                        parent = int(f.read().rsplit(")", 1)[1].split()[1])
                    children.setdefault(parent, []).append(int(entry))
                except (OSError, IndexError, ValueError):
                    pass
        ranks, todo = {}, [self.process.pid]
        while todo:
            pid = todo.pop()
            todo += children.get(pid, [])
            try:
                with open(f"/proc/{pid}/environ", "rb") as f:
                    env = dict(v.split(b"=", 1) for v in f.read().split(b"\0") if b"=" in v)
                if b"OMPI_COMM_WORLD_RANK" in env:
                    ranks[int(env[b"OMPI_COMM_WORLD_RANK"])] = pid
            except OSError:
                pass
        return ranks

    def status(self):
        with urllib.request.urlopen(self.base + "/status", timeout=10) as r:
            return json.load(r)

    def lowest_local_rates(self, seconds):
        """{rank: lowest local_fps} of the nodes' own reports, read once a second for `seconds` (each
        report covers the second before it: counting swaps between two /status reads would depend on
        when the reports fell)."""
        samples = []
        for _ in range(int(seconds)):
            time.sleep(1.0)
            samples.append({n["rank"]: n["local_fps"] for n in self.status()["nodes"]})
        return {r: min(s[r] for s in samples) for r in samples[0]}

    def wait_until(self, predicate, timeout, what):
        """predicate(status) until truthy; its last status when it never was is in the error."""
        deadline = time.monotonic() + timeout
        s = None
        while time.monotonic() < deadline:
            s = self.status()
            if predicate(s):
                return s
            time.sleep(0.1)
        raise SystemExit(f"not within {timeout} s: {what} (last /status: link {s and s['link']}, nodes {s and s['nodes']})")

    def stop(self, timeout=15):
        """SIGTERM to hrr-launch (relayed to rank 0); hrr-launch's status, or None when it had to be killed.
        A rank a test stopped (SIGSTOP) is let go on first: it is never left behind."""
        if self.process.poll() is None:
            for pid in self.ranks().values():
                try:
                    os.kill(pid, signal.SIGCONT)
                except OSError:
                    pass
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()  # takes mpirun along (PR_SET_PDEATHSIG)
                self.process.wait(timeout=10)
                return None
        return self.process.returncode
