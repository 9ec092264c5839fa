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
