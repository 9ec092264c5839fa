#!/usr/bin/env python3
"""The wand's menu, end to end (CONFIG.md §4a): the render server, `hrr-launch --local` and two display
nodes, the head and the wand from JSON datagrams on UDP.
- hidden at start; the menu button's press shows it before the head (`/status` `menu`: panel_to_room
  0.55 m ahead of the eyes), and every screen that sees it draws it, with its text, over the remote's
  image (the snapshot of /snapshot/<screen>.png shows many more light pixels than before);
- the wand's ray on an entry highlights it; the trigger activates it: "Layout: screens" switches the
  layout (the next requests are planned as cubemap6, `/status` `layout`), "Reset navigation" is reached
  the same way, "Close menu" hides it again; what the menu set is what GET /settings shows (the menu's
  settings go where a POST's go).

usage: menu_job.py HRR-LAUNCH HRR-RENDER-SERVER"""
import io
import json
import os
import shutil
import sys
import tempfile
import time
import urllib.error
import urllib.request

from PIL import Image

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from job_checks import Problems  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402
from wand import Wand, free_udp_port, pointing, translation  # noqa: E402

launcher, render_server = (os.path.abspath(a) for a in sys.argv[1:3])
problems = Problems()
check = problems.check
HEAD = [0.0, 1.4, 0.3]
WAND_AT = [0.15, 1.1, 0.1]
MENU, TRIGGER = 1 << 3, 1


def light_pixels(job, screen):
    """The snapshot's light pixels (the menu's text is light); None before the node sent one (404)."""
    try:
        with urllib.request.urlopen(f"{job.base}/snapshot/{screen}.png", timeout=10) as r:
            image = Image.open(io.BytesIO(r.read())).convert("RGB")
    except urllib.error.HTTPError as e:
        if e.code == 404:
            return None
        raise
    return sum(1 for p in image.getdata() if min(p) > 200)


def snapshots_until(job, predicate, timeout, what):
    """{screen: light pixels} of both screens' snapshots once predicate() holds of them (the nodes send one
    every 2 s), within `timeout`."""
    deadline = time.monotonic() + timeout
    while True:
        shown = {screen: light_pixels(job, screen) for screen in ("left", "right")}
        if None not in shown.values() and predicate(shown):
            return shown
        if time.monotonic() > deadline:
            raise SystemExit(f"not within {timeout} s: {what} (light pixels {shown})")
        time.sleep(0.2)


def press(job, wand, buttons):
    """The buttons held until a tick of the gateway has seen them, then let go."""
    wand.set(buttons=buttons)
    job.wait_until(lambda s: s["navigation"]["wand"]["buttons"] == buttons, 10, f"buttons {buttons} seen")
    wand.set(buttons=0)


def entry_centre(menu, label_start):
    """The room point at the centre of the first entry whose label starts so."""
    for e in menu["entries"]:
        if e["label"].startswith(label_start):
            x, y = (e["rect"][0] + e["rect"][2]) / 2, (e["rect"][1] + e["rect"][3]) / 2
            m = menu["panel_to_room"]
            return [m[0] * x + m[4] * y + m[12], m[1] * x + m[5] * y + m[13], m[2] * x + m[6] * y + m[14]], menu["entries"].index(e)
    raise SystemExit(f"no menu entry '{label_start}…' in {[e['label'] for e in menu['entries']]}")


def activate(job, wand, label_start):
    """Point at the entry, wait until the gateway highlights it, pull the trigger and let go."""
    s = job.status()
    target, index = entry_centre(s["menu"], label_start)
    wand.set(pose=pointing(WAND_AT, target), buttons=0)
    job.wait_until(lambda s: s["menu"].get("highlighted") == index, 10, f"'{label_start}' highlighted")
    press(job, wand, TRIGGER)


work = tempfile.mkdtemp(prefix="hrr-menu-")
job = server = wand = None
try:
    server, server_port = start_render_server(render_server)
    tracking_port = free_udp_port()
    config = motorbike_wall_config(
        server_port, 2, 320,
        views={"layout": "screens", "refresh": False},
        tracking={"source": "json", "bind": "127.0.0.1", "port": tracking_port, "head": HEAD},
        display={"rate_hz": 30, "wand_ray": True})
    job = ClusterJob(launcher, write_config(work, config), work)
    wand = Wand(tracking_port, HEAD, WAND_AT)
    job.wait_until(lambda s: s["frames"]["complete"] >= 1 and all(n["presented_frame"] >= 1 for n in s["nodes"])
                   and s["navigation"]["wand"]["tracked"], 60, "a frame on every node and the wand tracked")
    check(not job.status()["menu"]["open"], "the menu shows at start")
    before = snapshots_until(job, lambda shown: True, 20, "a snapshot of each screen without the menu")
    press(job, wand, MENU)
    s = job.wait_until(lambda s: s["menu"]["open"], 10, "the menu open after the menu button")
    centre = s["menu"]["panel_to_room"][12:15]
    print(f"menu open: '{s['menu']['title']}', {len(s['menu']['entries'])} entries, its centre at {[round(v, 3) for v in centre]}", flush=True)
    check(abs(centre[0] - HEAD[0]) < 1e-6 and abs(centre[1] - (HEAD[1] - 0.12)) < 1e-6 and abs(centre[2] - (HEAD[2] - 0.55)) < 1e-6,
          f"the panel is not 0.55 m before the eyes and 0.12 m below: {centre}")
    after = snapshots_until(job, lambda shown: sum(shown.values()) > sum(before.values()) + 500, 20, "the menu's text on the screens")
    print(f"light pixels on the screens before the menu {before}, with it {after}", flush=True)
    requested = job.status()["frames"]["requested"]
    activate(job, wand, "Layout:")
    s = job.wait_until(lambda s: s["layout"] == "cubemap6" and s["frames"]["requested"] > requested, 10, "the layout switched by the menu")
    check(s["menu"]["open"], "the menu closed on its own")
    with urllib.request.urlopen(f"{job.base}/settings", timeout=10) as r:
        effective = json.load(r)
    check(effective.get("views", {}).get("layout") == "cubemap6", f"GET /settings does not know of the menu's layout: {effective.get('views')}")
    job.wait_until(lambda s: any(e["label"] == "Layout: cubemap6" for e in s["menu"]["entries"]), 10, "the menu showing the new layout")
    activate(job, wand, "Reset navigation")
    activate(job, wand, "Close menu")
    job.wait_until(lambda s: not s["menu"]["open"], 10, "the menu closed by its entry")
    log = "".join(job.log)
    check("menu: layout" in log and "menu: reset_navigation" in log and "menu: close" in log, "the gateway's log does not say what the menu did")
    wand.stop()
    wand = None
    code = job.stop(timeout=30)
    check(code == 0, f"hrr-launch exited {code}")
    job = None
finally:
    if wand:
        wand.stop()
    if job:
        job.stop()
    if server:
        stop_process(server)

problems.verdict("menu: opened, operated by the ray and the trigger, closed")
shutil.rmtree(work, ignore_errors=True)
