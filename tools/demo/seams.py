#!/usr/bin/env python3
"""Where two screens of a CAVE meet: the edges they share in the room, and what their snapshots show on either
side of each. Along a shared edge both screens show the same points of the scene (the same eye, the same
light), so a seam is good when both sides show geometry at the same places and in the same shade:
- dark: the share of the edge where one side's outermost row shows background while the other side's shows
  geometry there and a little to either side (`margin` samples: a silhouette that crosses the edge at a slant
  is not a dark seam), in runs of at least `run` samples (a pixel-sized gap between a wheel's spokes is
  the scene's, not the seam's); the "black rows at the bottom of the front wall" of issue 28;
- step: the median difference in brightness (0..255) across the edge where both sides show geometry.

usage: seams.py STATUS.json SNAPSHOT_DIR"""
import json
import os
import sys

import numpy
from PIL import Image

BACKGROUND_LEVEL = 8  # a pixel whose channels all stay below this shows the background (display.background black)


def _edges(screen):
    """The screen's four edges as (start, end, pixels along it from start to end, from the rim inwards)."""
    bl, br, tl = (numpy.array(screen[k], dtype=float) for k in ("bottom_left", "bottom_right", "top_left"))
    tr = br + tl - bl
    w, h = screen["size"]
    return {
        "bottom": (bl, br, lambda t, k: (t * (w - 1), h - 1 - k)),
        "top": (tl, tr, lambda t, k: (t * (w - 1), k)),
        "left": (bl, tl, lambda t, k: (k, (1 - t) * (h - 1))),
        "right": (br, tr, lambda t, k: (w - 1 - k, (1 - t) * (h - 1))),
    }


def shared_edges(screens, tolerance_m=1e-3):
    """[(screen a, edge a, screen b, edge b, reversed)] for every pair of screens with an edge in common."""
    found = []
    for i, a in enumerate(screens):
        for b in screens[i + 1:]:
            for name_a, (a0, a1, _) in _edges(a).items():
                for name_b, (b0, b1, _) in _edges(b).items():
                    if numpy.linalg.norm(a0 - b0) < tolerance_m and numpy.linalg.norm(a1 - b1) < tolerance_m:
                        found.append((a, name_a, b, name_b, False))
                    elif numpy.linalg.norm(a0 - b1) < tolerance_m and numpy.linalg.norm(a1 - b0) < tolerance_m:
                        found.append((a, name_a, b, name_b, True))
    return found


def _rim(image, edge, samples, rows):
    """Per position along the edge: the mean colour of the outermost `rows` pixels and whether any shows geometry."""
    _, _, at = edge
    colour = numpy.zeros((samples, 3))
    geometry = numpy.zeros(samples, dtype=bool)
    for s in range(samples):
        t = (s + 0.5) / samples
        pixels = numpy.array([image[int(round(at(t, k)[1])), int(round(at(t, k)[0]))] for k in range(rows)], dtype=float)
        shown = pixels.max(axis=1) >= BACKGROUND_LEVEL
        geometry[s] = shown.any()
        colour[s] = pixels[shown].mean(axis=0) if shown.any() else 0
    return colour, geometry


def _inside(shown, margin):
    """Where `shown` holds at a position and `margin` positions to either side."""
    inside = shown.copy()
    for d in range(1, margin + 1):
        inside[d:] &= shown[:-d]
        inside[:-d] &= shown[d:]
        inside[:d] = inside[-d:] = False
    return inside


def _runs_of(mask, run):
    """`mask` with its runs shorter than `run` cleared."""
    out = numpy.zeros_like(mask)
    start = None
    for i, v in enumerate(list(mask) + [False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if i - start >= run:
                out[start:i] = True
            start = None
    return out


def seams(screens, snapshot_dir, rows=4, samples=200, margin=2, run=3):
    """[{seam: "a|b", dark: share of the edge, step: median brightness difference or None, geometry: share of the
    edge where either side shows geometry}] for every shared edge whose two snapshots exist."""
    images = {}
    for s in screens:
        path = os.path.join(snapshot_dir, s["name"] + ".png")
        if os.path.exists(path):
            images[s["name"]] = numpy.asarray(Image.open(path).convert("RGB"))
    out = []
    for a, edge_a, b, edge_b, reverse in shared_edges(screens):
        if a["name"] not in images or b["name"] not in images:
            continue
        colour_a, shown_a = _rim(images[a["name"]], _edges(a)[edge_a], samples, rows)
        colour_b, shown_b = _rim(images[b["name"]], _edges(b)[edge_b], samples, rows)
        _, outer_a = _rim(images[a["name"]], _edges(a)[edge_a], samples, 1)
        _, outer_b = _rim(images[b["name"]], _edges(b)[edge_b], samples, 1)
        if reverse:
            colour_b, shown_b, outer_b = colour_b[::-1], shown_b[::-1], outer_b[::-1]
        either = shown_a | shown_b
        both = shown_a & shown_b
        dark = _runs_of(_inside(outer_b, margin) & ~outer_a, run) | _runs_of(_inside(outer_a, margin) & ~outer_b, run)
        brightness = lambda c: c.mean(axis=1)
        step = float(numpy.median(numpy.abs(brightness(colour_a[both]) - brightness(colour_b[both])))) if both.any() else None
        out.append({"seam": f"{a['name']} {edge_a} | {b['name']} {edge_b}", "geometry": float(either.mean()),
                    "dark": float(dark.sum() / max(1, either.sum())), "step": step})
    return out


if __name__ == "__main__":
    with open(sys.argv[1]) as f:
        found = seams(json.load(f)["screens"], sys.argv[2])
    for s in found:
        step = f"{s['step']:.1f}" if s["step"] is not None else "-"
        print(f"{s['seam']:<28} geometry on {100 * s['geometry']:5.1f} % of the edge, dark on one side {100 * s['dark']:5.1f} %, step {step}")
