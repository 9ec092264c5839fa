#!/usr/bin/env python3
"""Every section of bench/RESULTS.md that holds figures, made from the JSON committed beside it
(bench/results/), one definition for both uses:

  reports.py write [--results-dir bench/results]   rewrites RESULTS.md's sections (what ./run bench does last)
  reports.py check                                 fails unless the committed RESULTS.md is exactly what the
                                                   committed JSON gives (part of ./run test)

Each section opens with the JSON it comes from and the commit and date of the run that wrote it
(results_md.py). A section whose JSON is missing is left as it is by `write` and is an error for `check`."""
import argparse
import difflib
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "e2e"))
from results_md import ROOT, replace_section  # noqa: E402

RESULTS = os.path.join(HERE, "RESULTS.md")
COMMAND = "./run bench"


def report_scripts(results_dir, plots_dir):
    """(section key, the report script's command line) in the order ./run bench runs them."""
    r = lambda name: os.path.join(results_dir, name)  # noqa: E731
    return [
        ("codec_bench", ["report_codecs.py", r("codec_bench.json"), "--command", COMMAND, "--plot", os.path.join(plots_dir, "codec_error_vs_time.png")]),
        ("render_bench", ["report_render.py", r("render_bench.json"), "--command", COMMAND]),
        ("fanout_bench", ["report_fanout.py", *[r(f"fanout_{n}.json") for n in (1, 2, 4, 8)], r("fanout_1_small_pages.json"), "--command", COMMAND]),
        ("reproject_bench", ["report_reproject.py", r("reproject_bench.json"), "--command", COMMAND,
                             "--plot", os.path.join(plots_dir, "reproject_error_vs_time.png")]),
        ("gl_reproject_bench", ["report_gl.py", r("gl_reproject_bench.json"), "--command", COMMAND]),
    ]


def write_swap_jitter(results_dir, results_path):
    path = os.path.join(results_dir, "swap_jitter.json")
    runs = [json.loads(line) for line in open(path) if line.strip()]
    lines = [f"Command: `{COMMAND}` (runs `bench/e2e/swap_jitter.py build/bin --nodes 2 --size 1200 --rate 30 --seconds 8 "
             f"--repetitions 3`, one JSON object a repetition). The render server on all cores, the gateway and {runs[0]['nodes']} display "
             f"nodes with {runs[0]['size']}² screens side by side (`points`), a head orbiting, so that every frame's tiles change and each "
             "frame decodes whole (JPEG colour, QUANT24 + LZ4 depth, the defaults), on the node's DecodeThread, off its frame loop. The "
             f"intervals are those of each node's last {int(runs[0]['seconds'] * runs[0]['rate_hz'])} swaps, from its swap log.",
             "",
             f"| repetition | remote Hz | local fps (of {runs[0]['rate_hz']}) | late swaps | swap interval p50 ms | p95 ms | max ms |",
             "|---|---|---|---|---|---|---|"]
    for i, run in enumerate(runs):
        nodes = run["per_node"]
        span = lambda f: f"{min(f(n) for n in nodes):.1f}–{max(f(n) for n in nodes):.1f}"  # noqa: E731
        lines.append(f"| {i + 1} | {run['remote_hz']:.1f} | {span(lambda n: n['local_fps'])} | "
                     f"{min(n['late_swaps'] for n in nodes)}–{max(n['late_swaps'] for n in nodes)} | {span(lambda n: n['interval_ms']['p50'])} | "
                     f"{span(lambda n: n['interval_ms']['p95'])} | {span(lambda n: n['interval_ms']['max'])} |")
    replace_section(results_path, "swap_jitter", "Decoding off the frame loop (`bench/e2e/swap_jitter.py`)", "\n".join(lines), sources=[path])


def write_e2e(results_dir, results_path):
    from run_e2e import auto_against_fixed, table  # the table run_e2e.py prints, from the rows it keeps
    path = os.path.join(results_dir, "e2e.json")
    rows = json.load(open(path))
    measured = {}
    for row in rows:
        key = (row.get("commit", "unknown"), row.get("date", "unknown"))
        measured[key] = measured.get(key, 0) + 1
    when = "; ".join(f"{n} row{'s' if n > 1 else ''} at commit `{c}` on {d}" for (c, d), n in sorted(measured.items(), key=lambda kv: kv[0][1]))
    section = (f"From `{os.path.relpath(path, ROOT)}` (each row keeps the commit and date it was measured at): {when}.\n\n"
               + table(rows) + "\n\n![end to end](results/e2e.png)\n\n`codecs.auto` against the best fixed chain measured on the same "
               "link and head (screens layout):\n\n" + auto_against_fixed(rows))
    replace_section(results_path, "e2e", "End to end: the seeds' Table 2 on this machine (`bench/e2e`)", section)


def write_timing_under_load(results_dir, results_path):
    path = os.path.join(results_dir, "timing_under_load.json")
    run = json.load(open(path))
    failures = run["failures"]
    rows = [f"| {name} | {count} of {run['runs']} |" for name, count in sorted(failures.items())] or [f"| none of the {run['tests']} | 0 of {run['runs']} |"]
    section = (f"From `{os.path.relpath(path, ROOT)}`, measured at commit `{run['commit']}` on {run['date']} (the file keeps its own: "
               "it is not part of `./run bench`).\n\n"
               f"Command: `{run['command']}`. `ctest -L {run['label']}` (every unit and loopback test, {run['tests']} of them; the MPI "
               f"and whole-system jobs hold rates, which a machine kept busy cannot give) run {run['runs']} times, in random order on "
               f"{run['cores']} cores, beside `{run['stress']}` (a worker busy on every core throughout); {run['seconds_per_run']['min']:.0f}–"
               f"{run['seconds_per_run']['max']:.0f} s a run. A test that waits on a condition or an injected clock passes however slow the "
               "machine is; one that sleeps and then looks, or holds a tight margin, fails here.\n\n"
               "| test | failed beside stress-ng |\n|---|---|\n" + "\n".join(rows))
    replace_section(results_path, "timing_under_load", "Timing tests under load (`bench/stress/timing_under_load.py`)", section)


def spread(values, digits=1):
    """min / median / max of `values`."""
    v = sorted(values)
    return f"{v[0]:.{digits}f} / {v[len(v) // 2]:.{digits}f} / {v[-1]:.{digits}f}"


def write_navigation(results_dir, results_path):
    path = os.path.join(results_dir, "navigation.json")
    run = json.load(open(path))
    lines = [f"From `{os.path.relpath(path, ROOT)}`, measured at commit `{run['commit']}`{'' if run['clean'] else ' with uncommitted changes'} "
             f"on {run['date']} (the file keeps its own), {run['cores']} cores.", "",
             f"Command: `{COMMAND}` (runs `{run['command']}`).", "",
             "**Motion to photon** (`/status` `motion_to_photon_ms`, CONFIG.md §5): a tracking datagram that moved the head or N arrives at "
             "the gateway → the last display node's report of a swap drawn with it, on the gateway's clock. The wand's joystick held fully "
             "forward, its datagrams at 100 Hz; the render server on all cores, the gateway and two nodes of 480² at 60 Hz; a fresh job "
             "each repetition, the two conditions interleaved. Stalled: the render server stopped (SIGSTOP) for the whole flight, the "
             "link up, no frame coming.", "",
             "| remote | repetitions | samples each | p50 ms (min / median / max) | p99 ms (min / median / max) | slowest node Hz | remote frames in the flight |",
             "|---|---|---|---|---|---|---|"]
    for stalled in (False, True):
        rs = [r for r in run["latency"] if r["stalled"] == stalled]
        lines.append(f"| {'stalled' if stalled else 'full rate'} | {len(rs)} | {min(r['samples'] for r in rs)}–{max(r['samples'] for r in rs)} | "
                     f"{spread([r['p50_ms'] for r in rs])} | {spread([r['p99_ms'] for r in rs])} | {spread([r['local_hz_min'] for r in rs])} | "
                     f"{min(r['remote_frames'] for r in rs)}–{max(r['remote_frames'] for r in rs)} |")
    lines += ["", "**A flight over link b** (10 MB/s, 200 ms RTT through `hrr-link-relay`): a scripted wand flying through the motorbike "
              "for 9 s (forward at half speed, a turn while flying, forward again; 0.5 m/s, 30°/s), the head still, two 480² nodes at "
              "60 Hz; the nodes' hole fraction (the share of a screen's pixels that no reprojected sample covered, measured about once "
              "a second on each node) over the flight: the error of navigating on old frames, beside the local rate it costs.", "",
              "| reprojection | slowest node Hz | remote Hz | holes: mean of screens | holes: worst screen-second | request → frame p50 ms | scene origin moved m |",
              "|---|---|---|---|---|---|---|"]
    for f in run["flight"]:
        lines.append(f"| {f['method']} | {f['local_hz_min']:.1f} | {f['remote_hz']:.1f} | {100 * f['hole_fraction_mean']:.2f} % | "
                     f"{100 * f['hole_fraction_max']:.2f} % | {f['latency_p50_ms']:.0f} | {f['flown_m']:.2f} |")
    lines += ["", "**The cut's cost at the server** (`render_bench`, the motorbike at 1440², all cores; the plane a PARAMETER, "
              "PROTOCOL.md): each ray's interval trimmed to the kept side.", "",
              "| render | ms (min / median / max) | repetitions |", "|---|---|---|"]
    for c in run["cut"]:
        if "clip_plane" in c["what"] or c["what"].startswith("Embree"):
            lines.append(f"| {c['what']} | {spread([c['ms']['min'], c['ms']['median'], c['ms']['max']])} | {c['repetitions']} |")
    replace_section(results_path, "navigation", "Navigation in the CAVE (`bench/navigation`)", "\n".join(lines))


def percent(x):
    return f"{100 * x:.1f} %"


def write_walls(results_dir, results_path):
    path = os.path.join(results_dir, "walls.json")
    run = json.load(open(path))
    head = ", ".join(f"{v:g}" for v in run["head"])
    lines = [f"From `{os.path.relpath(path, ROOT)}`, measured at commit `{run['commit']}`{'' if run['clean'] else ' with uncommitted changes'} "
             f"on {run['date']} (the file keeps its own), {run['cores']} cores.", "",
             f"Command: `{COMMAND}` (runs `bench/walls/run_walls.py build/bin`: `{run['command']}`).", "",
             f"The demo's CAVE (`config/demo-cave.json`: {run['screens']} walls of 480², the motorbike in the middle at 1.7×, the head at "
             f"({head}) beside its fairing, so that much of what each wall shows is under a metre from the eye: the hard case for parallax). "
             "The views are planned and ray-cast for that head (the reference renderer); each wall is then reprojected for a moved head as "
             "its node draws it and judged against a ray-cast of the moved head's own view of that wall. A hole is a pixel where that "
             "truth shows surface and the wall shows none; the rim is the outer 10 % of the wall's width and height, the interior the rest; "
             "each as a share of the truth's surface pixels there.", "",
             "**Guard band** (`views.guard_band`, CONFIG.md §3) against the remote pixels it costs, `adaptive`: a walk at 0.5 m/s for "
             "100 ms and 250 ms between a request and its frame (5 and 12.5 cm), left, right, forward and back; the mean of the 4 walls × "
             "4 directions and the worst wall-direction.", "",
             "| guard band | remote pixels (× the walls') | moved | rim holes: mean | rim: worst | interior holes: mean | interior: worst |",
             "|---|---|---|---|---|---|---|"]
    for r in run["guard_band"]:
        lines.append(f"| {r['band']:g} | {r['remote_pixels']:,} ({r['remote_pixels'] / r['screen_pixels']:.2f}) | {100 * r['moved_m']:g} cm "
                     f"({r['latency_ms']} ms) | {percent(r['rim']['mean'])} | {percent(r['rim']['worst'])} | {percent(r['interior']['mean'])} | "
                     f"{percent(r['interior']['worst'])} |")
    lines += ["", "**The remote stalled, the head moved 8 cm** (issue 28's verdict: no wall over 2 %), along each axis both ways, the worst "
              "of the 6 directions for each wall, rim / interior. `screens`: each wall drawn from its own view (as nodes draw it now); "
              "`screens+neighbours`: the same frame, each wall drawn from every wall's view (what the cube layouts do); `cubemap1+4/4`: "
              "the front face at `views.face_size` (1600² by default, 480² and 960² where the row says) and four half faces. Unmoved, every "
              "row has no hole.", "",
              "| views | method | remote pixels | " + " | ".join(s["screen"] for s in run["stalled"][0]["worst_of_6_directions"]) + " | worst | draw ms |",
              "|---|---|---|" + "---|" * (len(run["stalled"][0]["worst_of_6_directions"]) + 2)]
    for r in run["stalled"]:
        walls = r["worst_of_6_directions"]
        worst = max(max(w["rim"], w["interior"]) for w in walls)
        lines.append(f"| {r['layout']} | {r['method']} | {r['remote_pixels']:,} | " +
                     " | ".join(f"{percent(w['rim'])} / {percent(w['interior'])}" for w in walls) + f" | {percent(worst)} | "
                     f"{r['draw_ms']['median']:.1f} |")
    lines += ["", "**Hole filling, step by step** (issue 28; `displaynode/reproject/hole_fill.hpp`): the head moved 1, 5 and 10 cm left, "
              "right, forward and back from the pose the frame was rendered for; the mean rim and interior holes over the 4 walls × 4 "
              "directions, the worst wall-direction (rim or interior); `surface where none is`: of the pixels where the truth shows "
              "background, the share the wall shows surface on (a fill's stale or misplaced pixels, and the splats' overreach), mean; and "
              "a wall's draw time (its node's reprojection, one eye drawing them all as a node's does, warm; median over the 16 draws, "
              "min–max; 2 cores shared with nothing else, but the times of one run only). `frame before`: the node keeps the "
              "frame agreed on before the newest and fills the newest's holes from it, rendered 10 cm away (a walk at 0.5 m/s, the "
              "remote at 5 Hz): behind the head when the walk goes on, beside it when it has just turned 90°. `cubemap1+4/4`: every "
              "wall drawn from every face the node holds (neighbouring faces), 1600² faces.", "",
              "| step | method | moved | remote pixels | rim: mean | interior: mean | worst | surface where none is | draw ms |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in run["hole_filling"]:
        t = r["draw_ms"]
        lines.append(f"| {r['step']} | {r['method']} | {100 * r['moved_m']:g} cm | {r['remote_pixels']:,} | {percent(r['rim_mean'])} | "
                     f"{percent(r['interior_mean'])} | {percent(r['worst'])} | {percent(r['spurious_mean'])} | "
                     f"{t['median']:.1f} ({t['min']:.1f}–{t['max']:.1f}) |")
    walk = run["walk"]
    names = [s["screen"] for s in walk["rows"][0]["screens"]]
    lines += ["", f"**The walk in time**: the head walks at {walk['speed_m_s']:g} m/s along the CAVE's width, turning back every "
              f"0.6 m; the remote renders {1 / walk['frame_s']:g} frames/s, each for the head when it was requested and there "
              f"{1000 * walk['latency_s']:.0f} ms later; the node shows the newest frame there (and with `frame before` fills its holes "
              f"from the one before). Each wall against a ray-cast of the true pose at {walk['samples']} instants 0.1 s apart over two "
              "laps: rim / interior holes, mean (p95).", "",
              "| views | method | remote pixels | " + " | ".join(names) + " |", "|---|---|---|" + "---|" * len(names)]
    for r in walk["rows"]:
        cell = lambda s: f"{percent(s['rim']['mean'])} ({percent(s['rim']['p95'])}) / {percent(s['interior']['mean'])} ({percent(s['interior']['p95'])})"
        lines.append(f"| {r['way']} | {r['method']} | {r['remote_pixels']:,} | " + " | ".join(cell(s) for s in r["screens"]) + " |")
    lines += ["", "**Pose prediction** (`tracking.predict_ms`, CONFIG.md §3): a scripted walk, 0.5 m/s on a circle of 0.5 m, the head "
              "turning with the walk and bobbing 2 cm at 2 Hz, sampled at 60 Hz with 0.2 mm of noise, for 20 s. The error of the pose a "
              "tick uses against the true pose when its picture is shown L later: the newest sample as it is, and extrapolated with "
              "predict_ms = L (PosePredictor).", "",
              "| L | without: mm mean / p95 | without: ° mean / p95 | with: mm mean / p95 | with: ° mean / p95 |", "|---|---|---|---|---|"]
    for r in run["prediction"]:
        w, p = r["without"], r["with"]
        lines.append(f"| {r['latency_ms']} ms | {w['mm']['mean']:.1f} / {w['mm']['p95']:.1f} | {w['deg']['mean']:.2f} / {w['deg']['p95']:.2f} | "
                     f"{p['mm']['mean']:.1f} / {p['mm']['p95']:.1f} | {p['deg']['mean']:.2f} / {p['deg']['p95']:.2f} |")
    replace_section(results_path, "walls", "Seamless walls while the head moves (`bench/walls`)", "\n".join(lines))


def write_in_flight(results_dir, results_path):
    path = os.path.join(results_dir, "in_flight.json")
    run = json.load(open(path))
    ident = run["identity"]
    lines = [f"From `{os.path.relpath(path, ROOT)}`, measured at commit `{ident['commit']}`{'' if ident['clean'] else ' with uncommitted changes'} "
             f"on {ident['date']} (the file keeps its own).", "",
             f"Command: `{COMMAND}` (runs `bench/e2e/in_flight.py build/bin`).", "",
             "The e2e job (the render server on all cores behind `hrr-link-relay`, the gateway and the four 480² walls, timesteps "
             "playing at 30 fps), the head orbiting so that every frame is new, QUANT24+Zstd depth and JPEG colour, "
             f"{run['seconds']:g} s after 3 s of warm-up, {run['repetitions']} fresh jobs a row: remote frames/s and request→frame latency "
             "for a fixed `remote.requests_in_flight` and for `\"auto\"` (CONFIG.md's default), min / median / max.", "",
             "| link | requests in flight | remote Hz | latency p50 s | latency p95 s | link MB/s | slowest node Hz | auto's bound |",
             "|---|---|---|---|---|---|---|---|"]
    for r in run["rows"]:
        fmt = lambda s, d=1: f"{s['min']:.{d}f} / {s['median']:.{d}f} / {s['max']:.{d}f}"
        bound = ", ".join(str(b) for b in r["in_flight_limit"]) if r["requests_in_flight"] == "auto" else "–"
        lines.append(f"| {r['link_name']} | {r['requests_in_flight']} | {fmt(r['remote_hz'])} | {fmt(r['latency_p50_s'], 3)} | "
                     f"{fmt(r['latency_p95_s'], 3)} | {fmt(r['mb_per_s'], 2)} | {fmt(r['local_hz'], 0)} | {bound} |")
    replace_section(results_path, "in_flight", "Requests in flight over long links (`bench/e2e/in_flight.py`)", "\n".join(lines))


def write_all(results_dir, results_path, plots_dir, strict):
    missing = []
    for key, command in report_scripts(results_dir, plots_dir):
        inputs = [a for a in command[1:] if a.endswith(".json")]
        if not all(os.path.exists(i) for i in inputs):
            missing.append(key)
            continue
        subprocess.run([sys.executable, os.path.join(HERE, command[0]), *command[1:], "--results", results_path],
                       check=True, stdout=subprocess.DEVNULL)
    for key, name, writer in (("swap_jitter", "swap_jitter.json", write_swap_jitter), ("e2e", "e2e.json", write_e2e),
                              ("navigation", "navigation.json", write_navigation), ("walls", "walls.json", write_walls),
                              ("in_flight", "in_flight.json", write_in_flight),
                              ("timing_under_load", "timing_under_load.json", write_timing_under_load)):
        if os.path.exists(os.path.join(results_dir, name)):
            writer(results_dir, results_path)
        else:
            missing.append(key)
    if missing and strict:
        raise SystemExit(f"no committed JSON for the sections {', '.join(missing)}")
    return missing


def check(results_dir):
    text = open(RESULTS).read()
    with tempfile.TemporaryDirectory(prefix="hrr-results-check-") as work:
        copy = os.path.join(work, "RESULTS.md")
        shutil.copy(RESULTS, copy)
        plots = os.path.join(work, "results")  # where RESULTS.md's links to the plots point, beside the copy
        os.makedirs(plots)
        write_all(results_dir, copy, plots, strict=True)
        remade = open(copy).read()
    if remade != text:
        diff = list(difflib.unified_diff(text.splitlines(), remade.splitlines(), "bench/RESULTS.md (committed)",
                                         "bench/RESULTS.md (from the committed JSON)", lineterm="", n=1))
        print("\n".join(diff[:80]) + ("\n…" if len(diff) > 80 else ""))
        raise SystemExit(f"bench/RESULTS.md differs from what its committed JSON gives ({len(diff)} diff lines): "
                         "rerun ./run bench, or bench/reports.py write after editing a report")
    sections = text.count(":begin -->")
    print(f"results: every one of the {sections} sections of bench/RESULTS.md is what its committed JSON gives")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mode", choices=("write", "check"))
    p.add_argument("--results-dir", default=os.path.join(HERE, "results"))
    a = p.parse_args()
    if a.mode == "check":
        check(a.results_dir)
    else:
        missing = write_all(a.results_dir, RESULTS, a.results_dir, strict=False)
        print("bench/RESULTS.md rewritten" + (f"; left as they were (no JSON): {', '.join(missing)}" if missing else ""))


if __name__ == "__main__":
    main()
