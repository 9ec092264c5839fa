"""What the whole-system jobs check with: a list of problems that does not stop at the first (each
printed as it is found), ended by one verdict; and the swap logs (CONFIG.md §5) read and compared
across nodes."""
import csv
import os


class Problems:
    def __init__(self):
        self.found = []

    def check(self, ok, what):
        if not ok:
            self.found.append(what)
            print("FAIL:", what, flush=True)
        return ok

    def verdict(self, success_line, log_lines=()):
        """Raises SystemExit with every problem (after the job's last log lines), or prints success_line."""
        if self.found:
            print("".join(list(log_lines)[-40:]))
            raise SystemExit(f"{len(self.found)} problem(s): " + "; ".join(self.found))
        print(success_line)


def read_swap_logs(work, ranks):
    """{rank: {tick: frame_id}} from each rank's swaps-<rank>.csv in `work`."""
    logs = {}
    for rank in ranks:
        with open(os.path.join(work, f"swaps-{rank}.csv")) as f:
            logs[rank] = {int(r["tick"]): int(r["frame_id"]) for r in csv.DictReader(f)}
    return logs


def first_presented_after(work, ranks, frame):
    """{rank: presented_ns of its first swap showing a frame numbered above `frame`} (None when none did)."""
    first = {}
    for rank in ranks:
        first[rank] = None
        with open(os.path.join(work, f"swaps-{rank}.csv")) as f:
            for r in csv.DictReader(f):
                if int(r["frame_id"]) > frame:
                    first[rank] = int(r["presented_ns"])
                    break
    return first


def check_swap_agreement(problems, work, ranks, at_least):
    """The swap logs of `ranks` read, and checked: `at_least` ticks swapped by several nodes, the same frame
    on each at every one; printed. The logs, for further checks."""
    logs = read_swap_logs(work, ranks)
    shared, differ = swap_agreement(logs)
    problems.check(len(shared) >= at_least, f"only {len(shared)} ticks swapped by several nodes")
    problems.check(not differ, f"{len(differ)} of {len(shared)} ticks show different frames on different nodes (first: {differ[:3]})")
    print(f"swap logs: {len(shared)} ticks swapped by several nodes, the same frame on each at every one", flush=True)
    return logs


def swap_agreement(logs):
    """(ticks swapped by two nodes or more, those of them where the nodes showed different frames)."""
    ticks = sorted(set().union(*logs.values()))
    shared = [t for t in ticks if sum(t in log for log in logs.values()) >= 2]
    differ = [t for t in shared if len({log[t] for log in logs.values() if t in log}) > 1]
    return shared, differ


# A leak is growth that goes on: judged by the slope of RSS against time after warm-up, not by a share of
# where it started. A process fails when both hold:
# - its Theil–Sen slope (the median of the slopes between every two samples: a queue filling once, or one
#   huge page faulted in, moves it little) is above LEAK_KIB_PER_MIN;
# - it grew by more than LEAK_STEP_BYTES over the window (the medians of its first and last tenths): a
#   single step of malloc's heap onto a transparent huge page (2 MiB) is no leak.
# A leak of 0.8 MiB/min fails a window of 4 minutes or more (the 10-minute soak's is 8); a window of
# t seconds resolves leaks above LEAK_STEP_BYTES / t (3.1 MiB/min in the 60 s soak of ./run test).
LEAK_KIB_PER_MIN = 256
LEAK_STEP_BYTES = 2.5 * 2**20


def under_sanitizer(pid):
    """True when the process runs with ASan or TSan (their runtime libraries in its maps). ASan keeps freed
    memory in its quarantine (256 MiB by default) and TSan shadows every byte: their RSS says nothing of
    leaks, so the slope is judged on the release build, as the CPU-use figures are (ASan finds leaks itself)."""
    try:
        with open(f"/proc/{pid}/maps") as f:
            return any("libasan" in line or "libtsan" in line for line in f)
    except OSError:
        return False


def theil_sen_slope(points):
    """The median of the slopes between every two of [(t, y)] with distinct t; 0 for fewer than two."""
    slopes = [(b[1] - a[1]) / (b[0] - a[0]) for i, a in enumerate(points) for b in points[i + 1:] if b[0] != a[0]]
    slopes.sort()
    if not slopes:
        return 0.0
    middle = len(slopes) // 2
    return slopes[middle] if len(slopes) % 2 else (slopes[middle - 1] + slopes[middle]) / 2


def check_no_leak(problems, name, points, kib_per_min=LEAK_KIB_PER_MIN, step_bytes=LEAK_STEP_BYTES, judged=True):
    """points: [(seconds, RSS bytes)] after warm-up. Records a problem for a leak (above) when `judged`
    (False under a sanitizer: under_sanitizer); returns (slope in KiB/min, growth over the window in bytes)."""
    points = sorted(points)
    if len(points) < 4:
        problems.check(False, f"{name}: {len(points)} RSS samples, too few to judge a leak")
        return float("nan"), float("nan")
    slope = theil_sen_slope(points) * 60 / 1024
    tenth = max(1, len(points) // 10)
    ys = [y for _, y in points]
    growth = sorted(ys[-tenth:])[tenth // 2] - sorted(ys[:tenth])[tenth // 2]
    problems.check(not judged or not (slope > kib_per_min and growth > step_bytes),
                   f"{name}: RSS grows {slope:.0f} KiB/min ({growth / 2**20:.1f} MiB over {points[-1][0] - points[0][0]:.0f} s), "
                   f"over {kib_per_min} KiB/min and {step_bytes / 2**20:.1f} MiB")
    return slope, growth
