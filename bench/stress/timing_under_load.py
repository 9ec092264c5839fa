#!/usr/bin/env python3
"""The timing tests beside a full load: `ctest -L LABEL` run N times while stress-ng keeps every core
busy (--cpu 0: one worker a core), each test's failures counted. A test that waits on a condition or
an injected clock passes however slow the machine is; one that sleeps and then looks, or holds a tight
margin, fails here. Writes timing_under_load.json and .md to OUT (the table for bench/RESULTS.md).

usage: timing_under_load.py BUILD_DIR OUT_DIR [--runs 20] [--label "unit|loopback"] [--cpu-workers 2]"""
import argparse
import datetime
import json
import os
import re
import shutil
import subprocess
import sys
import time


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build_dir")
    parser.add_argument("out_dir")
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--label", default="unit|loopback")  # ctest -L: a regular expression
    parser.add_argument("--cpu-workers", type=int, default=os.cpu_count() or 2)
    args = parser.parse_args()
    if not shutil.which("stress-ng"):
        raise SystemExit("stress-ng is missing (Debian's stress-ng; ./run installs it)")
    os.makedirs(args.out_dir, exist_ok=True)
    failures, seen, durations = {}, set(), []
    stress = subprocess.Popen(["stress-ng", "--cpu", str(args.cpu_workers), "--timeout", "0", "--quiet"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)  # the workers at full load before the first run
        for run in range(args.runs):
            start = time.monotonic()
            out = subprocess.run(["ctest", "--test-dir", args.build_dir, "-L", args.label, "-j", str(os.cpu_count() or 2),
                                  "--timeout", "120", "--schedule-random"], capture_output=True, text=True)
            durations.append(time.monotonic() - start)
            for line in out.stdout.splitlines():
                m = re.search(r"Test +#\d+: (\S+).*? \.{3,}\s*(\*+\w+.*|Passed)", line)
                if m:
                    seen.add(m.group(1))
                    if m.group(2) != "Passed":
                        failures[m.group(1)] = failures.get(m.group(1), 0) + 1
            print(f"run {run + 1}/{args.runs}: {len(seen)} tests, failures so far {sum(failures.values())} "
                  f"({durations[-1]:.0f} s)", flush=True)
    finally:
        stress.terminate()
        stress.wait()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    report = {"date": datetime.date.today().isoformat(), "commit": commit, "label": args.label, "runs": args.runs,
              "stress": f"stress-ng --cpu {args.cpu_workers}", "cores": os.cpu_count(), "tests": len(seen),
              "failures": failures, "seconds_per_run": {"min": min(durations), "median": sorted(durations)[len(durations) // 2],
                                                        "max": max(durations)},
              "command": f"bench/stress/timing_under_load.py {args.build_dir} {args.out_dir} --runs {args.runs} --label {args.label}"}
    with open(os.path.join(args.out_dir, "timing_under_load.json"), "w") as f:
        json.dump(report, f, indent=1)
    rows = [f"| {name} | {count} of {args.runs} |" for name, count in sorted(failures.items())] or [f"| (none of {len(seen)}) | 0 of {args.runs} |"]
    table = "| test | failed beside stress-ng |\n|---|---|\n" + "\n".join(rows) + "\n"
    with open(os.path.join(args.out_dir, "timing_under_load.md"), "w") as f:
        f.write(table)
    print(table)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
