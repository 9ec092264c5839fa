#!/usr/bin/env python3
"""One picture of every screen's snapshot, the walls unfolded about the front wall (unfold.py).

usage: compose_overview.py STATUS.json SNAPSHOT_DIR OUT.png"""
import json
import os
import sys

from PIL import Image, ImageDraw

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from unfold import unfolded  # noqa: E402


def compose(screens, snapshot_dir, out_path, metres_to_px=None):
    placed = unfolded(screens)
    pts = [c for p in placed for c in (p["bl"], p["br"], p["tl"], [p["br"][0] + p["tl"][0] - p["bl"][0], p["br"][1] + p["tl"][1] - p["bl"][1]])]
    lo_x, hi_x = min(c[0] for c in pts), max(c[0] for c in pts)
    lo_y, hi_y = min(c[1] for c in pts), max(c[1] for c in pts)
    if metres_to_px is None:  # each screen near its own resolution
        metres_to_px = max(p["size"][0] / max(1e-9, ((p["br"][0] - p["bl"][0]) ** 2 + (p["br"][1] - p["bl"][1]) ** 2) ** 0.5) for p in placed)
    margin = 8
    width, height = int((hi_x - lo_x) * metres_to_px) + 2 * margin, int((hi_y - lo_y) * metres_to_px) + 2 * margin
    canvas = Image.new("RGB", (width, height), (24, 26, 30))
    draw = ImageDraw.Draw(canvas)
    to_px = lambda c: ((c[0] - lo_x) * metres_to_px + margin, (hi_y - c[1]) * metres_to_px + margin)
    for p in placed:
        path = os.path.join(snapshot_dir, p["name"] + ".png")
        tl, br, bl = to_px(p["tl"]), to_px(p["br"]), to_px(p["bl"])
        box_w = int(round(abs(br[0] - bl[0]) + abs(tl[0] - bl[0])))
        box_h = int(round(abs(br[1] - bl[1]) + abs(tl[1] - bl[1])))
        left, top = int(round(min(tl[0], bl[0], br[0]))), int(round(min(tl[1], bl[1], br[1])))
        if os.path.exists(path):
            image = Image.open(path).convert("RGB")
            # Axis-aligned walls only need a flip or a resize; the image's x runs bl -> br, its y tl -> bl.
            if br[0] < bl[0]:
                image = image.transpose(Image.FLIP_LEFT_RIGHT)
            if bl[1] < tl[1]:
                image = image.transpose(Image.FLIP_TOP_BOTTOM)
            canvas.paste(image.resize((max(1, box_w), max(1, box_h))), (left, top))
        else:
            draw.rectangle([left, top, left + box_w, top + box_h], outline=(200, 60, 60))
        draw.rectangle([left, top, left + box_w - 1, top + box_h - 1], outline=(90, 90, 90))
        draw.text((left + 6, top + 4), p["name"], fill=(255, 255, 255))
    canvas.save(out_path)
    return out_path


if __name__ == "__main__":
    status_file, snapshot_dir, out = sys.argv[1:4]
    with open(status_file) as f:
        compose(json.load(f)["screens"], snapshot_dir, out)
    print(out)
