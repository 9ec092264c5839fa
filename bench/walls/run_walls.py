#!/usr/bin/env python3
"""Seamless walls while the head moves (issue 28): runs walls_bench (its own header says what it measures) on
the demo's CAVE, config/demo-cave.json, and prints its JSON with the commit, date and cores it ran on.

usage: run_walls.py BIN_DIR [CONFIG]"""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench"))
from results_md import run_identity  # noqa: E402

bin_dir = sys.argv[1]
config = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "config", "demo-cave.json")
out = subprocess.run([os.path.join(bin_dir, "walls_bench"), config], check=True, capture_output=True, text=True).stdout
result = json.loads(out)
result.update(run_identity(), cores=os.cpu_count(), command=f"walls_bench {os.path.relpath(config, ROOT)}")
print(json.dumps(result, indent=1))
