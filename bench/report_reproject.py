#!/usr/bin/env python3
"""reproject_bench's table for bench/RESULTS.md and its plot of error against
run time (bench/results/reproject_error_vs_time.png)."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from results_md import replace_section  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("file")
    p.add_argument("--command", default="./run bench")
    p.add_argument("--results", default=os.path.join(os.path.dirname(__file__), "RESULTS.md"))
    p.add_argument("--plot", default=os.path.join(os.path.dirname(__file__), "results", "reproject_error_vs_time.png"))
    a = p.parse_args()
    r = json.load(open(a.file))
    lines = [f"Command: `{a.command}` (runs `build/bin/reproject_bench`, then `bench/report_reproject.py`). Input: {r['input']}, "
             f"{r['size']}² source and screen, ray-cast by EmbreeRenderer; each pose offset's ground truth ray-cast directly at the new "
             f"pose. Time per frame: median (min–max) of {r['repetitions']} runs on {r['threads']} threads. Wrong pixels: a channel off by "
             "more than 24. `asis` is the image not reprojected: the error of doing nothing. `none` is the control, the same pose again: "
             "every method must be perfect there (it is: PSNR 99 means identical). The close-up is unforgiving: 1° turns the view by "
             "40 pixels, and the mesh's coincident surfaces make a fine speckle that resampling at other sub-pixel positions "
             "changes, so wrong pixels stay high even for a pure rotation; compare the methods with each other and with `asis`.",
             "",
             "Pixels a point: what a drawn point's splat covers, summed over the points and divided by them (`points` and `adaptive`): "
             "1 where every point fills one pixel; more where a surface grew (about the square of its magnification) or where splats overlap, "
             "which is what a splat costs.",
             "",
             "| pose offset | method | ms per frame | PSNR dB | wrong pixels | hole fraction | pixels a point |",
             "|---|---|---|---|---|---|---|"]
    for run in r["runs"]:
        t = run["ms"]
        per_point = run.get("pixels_per_point")
        per_point_text = f"{per_point:.2f}" if per_point is not None else "–"
        lines.append(f"| {run['offset']} | {run['method']} | {t['median']:.1f} ({t['min']:.1f}–{t['max']:.1f}) | {run['psnr_db']:.2f} | "
                     f"{100 * run['wrong_pixels']:.1f} % | {100 * run['hole_fraction']:.2f} % | {per_point_text} |")
    compositing = r.get("compositing", [])
    if compositing:
        lines += ["", "What a display node does a frame with `adaptive` and local content (`compositing`, timed alone): clear the target, "
                  "reproject, draw the local layer (a panel through the surface at the view's centre, facing the eye, over the left half "
                  "of the view, half of it in front of the remote's geometry and half behind, and the menu), straight into the screen's image as a node does at views.scale 1; "
                  "interleaved with `adaptive` alone (the first column), one eye. A stereo screen draws two; a cube layout reprojects "
                  "every face that can add to a screen; the next frame's decoding shares the cores.", "",
                  "| pose offset | adaptive ms | adaptive + compositing ms |", "|---|---|---|"]
        for row in compositing:
            t, a_ = row["ms"], row.get("adaptive_ms")
            a_text = f"{a_['median']:.1f} ({a_['min']:.1f}–{a_['max']:.1f})" if a_ else "–"
            lines.append(f"| {row['offset']} | {a_text} | {t['median']:.1f} ({t['min']:.1f}–{t['max']:.1f}) |")
        worst = max(row["ms"]["median"] for row in compositing)
        whole = r["size"] == 1600 and not r.get("method_filter") and not r.get("offset_filter") and len(compositing) == 7
        lines += ["", f"Target: `adaptive` + compositing within 16 ms a 1600² eye (the slowest offset's median) — "
                  f"{'**met**' if worst <= 16 else '**not met**'}: {worst:.1f} ms." if whole else
                  "Target: not judged: this run left out offsets or methods, or was not at 1600²."]
    else:
        lines += ["", "Target: `adaptive` + compositing within 16 ms — not judged: the run has no compositing rows."]
    lines += ["", "![error against run time](results/reproject_error_vs_time.png)"]
    replace_section(a.results, "reproject_bench", "Reprojection: error against run time (`bench/reproject_bench`)", "\n".join(lines), sources=[a.file])
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: the plot is left out", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, marker in (("asis", "s"), ("points", "o"), ("adaptive", "^"), ("mesh", "D"), ("mesh-holes", "v")):
        runs = [run for run in r["runs"] if run["method"] == method]
        ax.scatter([run["ms"]["median"] for run in runs], [run["psnr_db"] for run in runs], marker=marker, label=method)
        for run in runs:
            ax.annotate(run["offset"], (run["ms"]["median"], run["psnr_db"]), fontsize=6, xytext=(3, 2), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_xlabel("ms per frame (log)")
    ax.set_ylabel("PSNR against ground truth (dB)")
    ax.set_title(f"Reprojection at {r['size']}²: error against run time")
    ax.legend()
    ax.grid(True, alpha=0.3)
    os.makedirs(os.path.dirname(a.plot), exist_ok=True)
    fig.tight_layout()
    fig.savefig(a.plot, dpi=120)


if __name__ == "__main__":
    main()
