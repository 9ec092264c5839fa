#!/usr/bin/env python3
"""Runs one test command and judges both its exit code and its output.

ctest's PASS_REGULAR_EXPRESSION alone ignores the exit code: a sanitizer's report or a crash after the
success line would pass. Every command-line and job test goes through this instead:

    judge.py --exit 2 --expect='is not a number in 1..1024' -- hrr-render-server --threads zero

passes when the command exits with exactly that status and its output (stdout and stderr together, also
passed through as they come) matches the Python regular expression. --exit may be given more than once
(any of them). A command killed by a signal fails, whatever it printed.
"""
import argparse
import re
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exit", type=int, action="append", dest="exits", help="the expected exit status [0]")
    parser.add_argument("--expect", action="append", default=[], help="a regular expression the output must match")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command given")
    exits = args.exits or [0]
    try:
        child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    except OSError as e:
        print(f"judge: cannot run {command[0]}: {e}", flush=True)
        return 1
    output = bytearray()
    for chunk in iter(lambda: child.stdout.read1(65536), b""):
        output += chunk
        sys.stdout.buffer.write(chunk)
        sys.stdout.flush()
    status = child.wait()
    text = output.decode("utf-8", "replace")
    problems = []
    if status < 0:
        problems.append(f"killed by signal {-status}")
    elif status not in exits:
        problems.append(f"exit status {status}, expected {' or '.join(map(str, exits))}")
    problems += [f"no output matches {pattern!r}" for pattern in args.expect if not re.search(pattern, text, re.MULTILINE)]
    if problems:
        print("judge: FAILED: " + "; ".join(problems), flush=True)
        return 1
    print(f"judge: exit {status} and the expected output", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
