#!/usr/bin/env python3
"""tools/demo/seams.py judges where two walls meet by their snapshots alone. On pictures the test draws:
a front wall and a floor that continue each other give no dark share and no step; the same with the front
wall's bottom four rows black (issue 28's seam) gives a dark share near the geometry's; a floor a shade
brighter gives that step; a slanted silhouette and a one-pixel gap do not count as dark. Prints "seams: ok"."""
import json
import os
import sys
import tempfile

import numpy
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools", "demo"))
from seams import seams  # noqa: E402

SCREENS = [{"name": "front", "size": [200, 100], "bottom_left": [-1, 0, -1], "bottom_right": [1, 0, -1], "top_left": [-1, 1, -1]},
           {"name": "floor", "size": [200, 100], "bottom_left": [-1, 0, 0], "bottom_right": [1, 0, 0], "top_left": [-1, 0, -1]}]


def check(front, floor, want_dark, want_step, what):
    with tempfile.TemporaryDirectory() as d:
        Image.fromarray(front).save(os.path.join(d, "front.png"))
        Image.fromarray(floor).save(os.path.join(d, "floor.png"))
        found = seams(SCREENS, d)
    if len(found) != 1 or found[0]["seam"] != "front bottom | floor top":
        raise SystemExit(f"FAIL {what}: expected the one seam front bottom | floor top, found {json.dumps(found)}")
    s = found[0]
    if abs(s["dark"] - want_dark) > 0.06 or abs((s["step"] or 0) - want_step) > 1.0:
        raise SystemExit(f"FAIL {what}: dark {s['dark']:.3f} (want {want_dark}), step {s['step']} (want {want_step})")
    print(f"{what}: dark {s['dark']:.3f}, step {s['step']}")


def pictures():
    """A bar of geometry from x 50 to 150 that runs down the front wall and on over the floor's top rows."""
    front = numpy.zeros((100, 200, 3), dtype=numpy.uint8)
    floor = numpy.zeros((100, 200, 3), dtype=numpy.uint8)
    front[40:, 50:150] = (120, 90, 60)
    floor[:30, 50:150] = (120, 90, 60)
    return front, floor


front, floor = pictures()
check(front, floor, 0.0, 0.0, "continuous")
dark = front.copy()
dark[96:, :] = 0  # the bottom four rows hold nothing
check(dark, floor, 1.0, 0.0, "front's bottom four rows black")
half = front.copy()
half[96:, 100:] = 0
check(half, floor, 0.5, 0.0, "half of them black")
brighter = floor.copy()
brighter[:30, 50:150] = (140, 110, 80)
check(front, brighter, 0.0, 20.0, "the floor 20 levels brighter")
slanted = front.copy()
slanted[99, 50:53] = 0  # a silhouette crossing the edge at a slant: a pixel or two off
slanted[99, 120] = 0  # a one-pixel gap
check(slanted, floor, 0.0, 0.0, "a slanted silhouette and a gap")
print("seams: ok")
