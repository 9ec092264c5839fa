#!/usr/bin/env python3
"""The display cluster as an operator runs it (CONFIG.md §1, §5): `hrr-launch --local` starts the MPI
job (the gateway and two hrr-displaynode ranks) against hrr-render-server on loopback, with a token
on the status endpoint. Through that endpoint alone:
- every path refuses a missing or wrong token (401), and takes the bearer header or the cookie;
- a Host that names another site gets 403 (DNS rebinding), 127.0.0.1 and localhost are served;
- a POST nested 20 000 levels deep gets 400, and every rank lives on;
- an address that tried 10 wrong tokens in the minute gets 429, the right token still passes;
- /metrics parses with python3-prometheus-client's parser and agrees with /status taken around it;
- POST /settings and SIGHUP (to hrr-launch, which relays it) change the layout and the codecs
  without a reconnect (the same `connects`);
- /snapshot/<screen>.png is a PNG of the screen's size;
- the live page, in headless Chromium, draws its graphs from live data, shows both screens'
  thumbnails, and shows the link going down when the server is killed and up when it is back;
- SIGTERM to hrr-launch stops every rank, and hrr-launch exits 0.

usage: operations_job.py HRR-LAUNCH HRR-RENDER-SERVER [SCREENSHOT.png]"""
import http.client
import io
import json
import os
import shutil
import re
import signal
import socket
import struct
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.parse
import urllib.request

from PIL import Image
from prometheus_client.parser import text_string_to_metric_families

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402
from cdp_browser import Browser  # noqa: E402

launcher, render_server = (os.path.abspath(a) for a in sys.argv[1:3])
screenshot = sys.argv[3] if len(sys.argv) > 3 else None
TOKEN = "ops 7f3a/+=&x 0123456789"  # characters that must travel percent-encoded in ?token=; 16 or more (CONFIG.md §3a)
problems = []


def check(ok, what):
    if not ok:
        problems.append(what)
        print("FAIL:", what, flush=True)
    return ok


def request(url, token=TOKEN, body=None):
    headers = {"Authorization": f"Bearer {token}"} if token is not None else {}
    if body is not None:
        headers["Content-Type"] = "application/json"
    req = urllib.request.Request(url, data=body.encode() if body is not None else None, headers=headers, method="POST" if body is not None else "GET")
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def request_for_host(base, host, path="/status", token=TOKEN):
    """A GET whose Host header names `host` (None: no Host at all), as a page elsewhere would send it."""
    address, port = base[len("http://"):].rsplit(":", 1)
    connection = http.client.HTTPConnection(address, int(port), timeout=10)
    try:
        connection.putrequest("GET", path, skip_host=True)
        if host is not None:
            connection.putheader("Host", host)
        connection.putheader("Authorization", f"Bearer {token}")
        connection.endheaders()
        response = connection.getresponse()
        return response.status, response.read()
    finally:
        connection.close()


def status(base):
    code, body = request(base + "/status")
    if code != 200:
        raise SystemExit(f"/status: {code} {body[:200]!r}")
    return json.loads(body)


def geometry_fraction(png):
    """The fraction of a screen image's pixels that are not its most common colour (the background)."""
    image = Image.open(io.BytesIO(png)).convert("RGB")
    counts = image.getcolors(image.width * image.height)
    return 1 - max(c for c, _ in counts) / (image.width * image.height)


def wait_until(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.2)
    raise SystemExit(f"not within {timeout} s: {what}")


work = tempfile.mkdtemp(prefix="hrr-ops-")
server, port = start_render_server(render_server)
with open(os.open(os.path.join(work, "token"), os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:  # readable by its owner alone
    f.write(f"  {TOKEN}\n")
config = {
    "version": 1,
    "name": "operations test",
    "remote": {"role": "connect", "address": f"127.0.0.1:{port}", "reconnect_ms": [100, 500], "heartbeat_ms": 300, "timeout_ms": 1500},
    "views": {"layout": "screens", "scale": 0.25},
    "scene": {"to_room": [1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, -0.73, 0, -1.2, 1]},
    "tracking": {"source": "scripted", "head": [0, 1.2, 0.5], "script": {"path": "sway", "period_s": 4, "radius_m": 0.2}},
    "display": {"rate_hz": 30, "reprojection": "adaptive", "link_indicator_s": 1},
    "nodes": [{"rank": 1}, {"rank": 2}],
    "screens": [
        {"name": "left", "node": 1, "size": [480, 480], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [0, 0, -1.5], "top_left": [-1.5, 1.5, -1.5]},
        {"name": "right", "node": 2, "size": [480, 480], "bottom_left": [0, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [0, 1.5, -1.5]},
    ],
    "status": {"listen": "127.0.0.1:0", "token_file": "token"},
}
config_path = os.path.join(work, "cluster.json")
with open(config_path, "w") as f:
    json.dump(config, f)

# systemd's side of Type=notify: a datagram socket named by NOTIFY_SOCKET, a watchdog of 2 s. WATCHDOG_PID
# names this script, as systemd names the unit's main process: hrr-launch must drop it for the gateway.
notify_path = os.path.join(work, "notify.sock")
notify_socket = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
notify_socket.bind(notify_path)
notifications = []


def collect_notifications():
    while True:
        try:
            notifications.append(notify_socket.recv(4096).decode())
        except OSError:
            return


threading.Thread(target=collect_notifications, daemon=True).start()
environment = dict(os.environ, NOTIFY_SOCKET=notify_path, WATCHDOG_USEC="2000000", WATCHDOG_PID=str(os.getpid()))
job = None
browser = None
try:
    job = ClusterJob(launcher, config_path, work, env=environment)
    base = job.base
    wait_until(lambda: status(base)["frames"]["complete"] >= 3, 60, "three complete frames")

    # Every rank's malloc asks for huge pages (docs/operations.md, "Huge pages"): hrr-launch adds the tunable to its
    # own GLIBC_TUNABLES (this test's), unless that names it already; and the gateway says what it asked for.
    def hugetlb(tunables):  # the last glibc.malloc.hugetlb=V, as glibc reads it
        values = [e.split("=", 1)[1] for e in tunables.split(":") if e.startswith("glibc.malloc.hugetlb=")]
        return values[-1] if values else None
    mine = os.environ.get("GLIBC_TUNABLES", "")
    expected = mine if hugetlb(mine) is not None else (mine + ":" if mine else "") + "glibc.malloc.hugetlb=1"
    tunables = {}
    for rank, pid in job.ranks().items():
        with open(f"/proc/{pid}/environ", "rb") as f:
            tunables[rank] = dict(v.split(b"=", 1) for v in f.read().split(b"\0") if b"=" in v).get(b"GLIBC_TUNABLES", b"").decode()
    check(sorted(tunables) == [0, 1, 2] and all(t == expected for t in tunables.values()), f"GLIBC_TUNABLES of the ranks: {tunables}, not '{expected}'")
    thp_path = "/sys/kernel/mm/transparent_hugepage/enabled"
    thp = open(thp_path).read() if os.path.exists(thp_path) else ""
    digits = re.match(r"\d*", hugetlb(expected) or "").group()
    asked = int(digits) if digits else 0
    pages_line = ("HugeTLB pool" if asked >= 2 else "malloc gets transparent huge pages" if "[always]" in thp or ("[madvise]" in thp and asked == 1)
                  else "tile memory on 4 KiB pages")
    check(any(pages_line in line for line in job.log), f"the gateway did not log '{pages_line}' (THP: {thp.strip() or 'no setting'})")
    print(f"huge pages: every rank has GLIBC_TUNABLES={expected}; the gateway logged '{pages_line}'", flush=True)

    # The token, on every path.
    for path in ("/", "/status", "/metrics", "/settings", "/snapshot/left.png"):
        check(request(base + path, token=None)[0] == 401, f"{path} without the token is not 401")
        check(request(base + path, token="wrong")[0] == 401, f"{path} with a wrong token is not 401")
    check(request(base + "/nope")[0] == 404, "an unknown path is not 404")

    # Host: an address or localhost is served; another site's name is refused before the token is looked at.
    port_part = base.rsplit(":", 1)[1]
    for host in (f"127.0.0.1:{port_part}", f"localhost:{port_part}", "localhost"):
        check(request_for_host(base, host)[0] == 200, f"Host {host} is not served")
    for host in (f"rebound.example:{port_part}", "evil.example"):
        code, body = request_for_host(base, host)
        check(code == 403, f"Host {host}: {code}, not 403")
    check(request_for_host(base, None)[0] == 400, "no Host header is not 400")
    print("host check: 127.0.0.1 and localhost 200, other names 403, none 400", flush=True)

    # A body nested 20 000 deep: 400 before any recursive step sees it, and every rank lives on.
    for deep in ("[" * 20000 + "]" * 20000, '{"codecs":' * 5000 + "1" + "}" * 5000):
        code, body = request(base + "/settings", body=deep)
        check(code == 400 and b"nest deeper than 32 levels" in body, f"POST nested 20 000 deep: {code} {body[:200]!r}")
    check(job.process.poll() is None and len(job.ranks()) == 3, f"a rank died after the deep POSTs: {job.ranks()}")
    frames = status(base)["frames"]["complete"]
    wait_until(lambda: status(base)["frames"]["complete"] > frames, 20, "new frames after the deep POSTs")
    print("request limits: POSTs nested 20 000 and 5 000 deep got 400, every rank lives", flush=True)

    # /metrics: a real parser, and the same figures as /status around it.
    before = status(base)
    code, text = request(base + "/metrics")
    after = status(base)
    families = {f.name: f for f in text_string_to_metric_families(text.decode())}
    samples = [s for f in families.values() for s in f.samples]

    def value(name, labels=None):
        found = [s.value for s in samples if s.name == name and (labels is None or s.labels == labels)]
        if not found:
            raise SystemExit(f"/metrics has no sample {name} {labels or ''}")
        return found[0]
    check(families["hrr_link_bytes_in"].type == "counter", "hrr_link_bytes_in is not a counter")
    check(families["hrr_request_latency_seconds"].type == "histogram", "the latency is not a histogram")
    for metric, field in (("hrr_link_bytes_in_total", ("link", "bytes_in")), ("hrr_frames_complete_total", ("frames", "complete")),
                          ("hrr_tiles_received_total", ("tiles", "received")), ("hrr_link_connects_total", ("link", "connects"))):
        lo, hi = before[field[0]][field[1]], after[field[0]][field[1]]
        check(lo <= value(metric) <= hi, f"{metric} {value(metric)} is not within /status's {lo}..{hi}")
    count = value("hrr_request_latency_seconds_count")
    check(0 < count <= after["frames"]["complete"], f"latency count {count} for {after['frames']['complete']} complete frames")
    check(value("hrr_request_latency_seconds_bucket", {"le": "+Inf"}) == count, "the +Inf bucket is not the count")
    for n in after["nodes"]:
        sent = value("hrr_node_tiles_sent_total", {"rank": str(n["rank"])})
        check(sent <= n["tiles_sent"], f"node {n['rank']}: tiles_sent {sent} > {n['tiles_sent']}")
    print(f"/metrics: {len(families)} families parsed; bytes in {value('hrr_link_bytes_in_total'):.0f}, latency count {count:.0f}", flush=True)

    # POST /settings and SIGHUP change layout and codecs on the running link.
    code, body = request(base + "/settings", body=json.dumps({"views": {"layout": "cubemap5", "face_size": 256}, "codecs": {"depth": "zfp"}}))
    check(code == 200, f"POST /settings: {code} {body[:300]!r}")
    effective = json.loads(body) if code == 200 else {}
    check(effective.get("views", {}).get("layout") == "cubemap5" and effective.get("codecs", {}).get("depth") == "zfp",
          f"POST /settings answered {effective}")
    code, body = request(base + "/settings", body=json.dumps({"nodes": []}))
    check(code == 400 and b"/nodes: not a run-time setting" in body, f"POST /settings of nodes: {code} {body[:200]!r}")
    wait_until(lambda: status(base)["layout"] == "cubemap5", 10, "the layout cubemap5 in /status")
    done_before = status(base)["frames"]["complete"]
    wait_until(lambda: status(base)["frames"]["complete"] >= done_before + 2, 60, "frames in cubemap5")
    # The nodes reproject the cube faces now (the frames say how they were planned): the bike is still there.
    time.sleep(3)  # a screen image taken after the cube frames were shown (the nodes send one every 2 s)
    for name in ("left", "right"):
        code, png = request(f"{base}/snapshot/{name}.png")
        fraction = geometry_fraction(png) if code == 200 else 0
        check(fraction > 0.05, f"{name} shows {fraction:.1%} geometry with the cubemap5 layout")
    config["codecs"] = {"depth": "quant16", "color": "rgba8", "color_entropy": "lz4"}
    with open(config_path, "w") as f:
        json.dump(config, f)
    job.process.send_signal(signal.SIGHUP)  # hrr-launch relays it to rank 0, which reloads the file
    wait_until(lambda: json.loads(request(base + "/settings")[1])["codecs"]["depth"] == "quant16", 10, "SIGHUP's codecs in /settings")
    reloaded = json.loads(request(base + "/settings")[1])
    check(reloaded["views"]["layout"] == "screens", f"after SIGHUP the file's layout wins over the POST: {reloaded['views']['layout']}")
    check(status(base)["link"]["connects"] == 1, "a settings change reconnected the link")
    done_before = status(base)["frames"]["complete"]
    wait_until(lambda: status(base)["frames"]["complete"] >= done_before + 2, 60, "frames after SIGHUP")
    print("settings: POST /settings and SIGHUP applied on the same link", flush=True)

    # Snapshots: each screen's last presented image, a PNG of its size.
    def snapshot(name):
        code, png = request(f"{base}/snapshot/{name}.png")
        return png if code == 200 else None
    for name in ("left", "right"):
        png = wait_until(lambda: snapshot(name), 20, f"a snapshot of {name}")
        check(png[:8] == b"\x89PNG\r\n\x1a\n", f"{name}: not a PNG")
        width, height = struct.unpack(">II", png[16:24])
        check((width, height) == (480, 480), f"{name}: snapshot {width}x{height}, not 480x480")

    # The live page in a real browser: the token by ?token= (the cookie), graphs, thumbnails, link down and up.
    browser = Browser(width=1400, height=1250)
    browser.open(f"{base}/?token={urllib.parse.quote(TOKEN, safe='')}")
    browser.wait_for("Number(document.body.dataset.updates) >= 5", 30, "five updates from /status")
    check(browser.evaluate("document.getElementById('link-state').textContent") == "up", "the page does not show the link up")
    for graph in ("graph-bandwidth", "graph-latency", "graph-rates"):
        points = browser.wait_for(f"Number(document.getElementById('{graph}').dataset.points) > 2 && document.getElementById('{graph}').dataset.points",
                                  20, f"points on {graph}")
        print(f"page: {graph} draws {points} points", flush=True)
    check(browser.evaluate("Object.values(history.series).every(s => s.length === history.t.length)"),
          "a graph's series is not one value per sample time")
    thumbs = browser.wait_for("(() => { const t = [...document.querySelectorAll('img.thumb')];"
                              " return t.length === 2 && t.every(i => i.naturalWidth === 480) && t.map(i => i.dataset.screen).join(','); })()",
                              20, "both screens' thumbnails loaded")
    check(thumbs == "left,right", f"thumbnails of {thumbs}")
    node_rows = browser.evaluate("document.querySelectorAll('#nodes tr').length")
    check(node_rows == 3, f"the node table has {node_rows} rows, not a header and 2 nodes")
    if screenshot:
        browser.wait_for("Number(document.body.dataset.updates) >= 12", 30, "twelve updates, for the screenshot's graphs")
        print("page: screenshot", browser.screenshot(screenshot), flush=True)

    server.send_signal(signal.SIGTERM)
    server.wait(timeout=10)
    shown = browser.wait_for("document.getElementById('link-state').textContent !== 'up' && document.getElementById('link-state').textContent",
                             15, "the link shown down once the server is gone")
    print(f"page: link shown '{shown}' with the server gone", flush=True)
    # The link down: every node keeps its local rate, showing the last complete frame. (The nodes report
    # once a second: the first look waits for reports made after the link went down.)
    time.sleep(1.2)
    down_1 = status(base)
    time.sleep(1.5)
    down_2 = status(base)
    for a, b in zip(down_1["nodes"], down_2["nodes"]):
        check(b["swaps"] - a["swaps"] >= 20, f"node {a['rank']}: {b['swaps'] - a['swaps']} swaps in 1.5 s with the link down (30 Hz)")
        check(b["presented_frame"] == a["presented_frame"] > 0, f"node {a['rank']}: frame {a['presented_frame']} -> {b['presented_frame']} with the link down")
    server, _ = start_render_server(render_server, port)
    browser.wait_for("document.getElementById('link-state').textContent === 'up'", 30, "the link shown up again")
    check(status(base)["link"]["connects"] == 2, f"connects {status(base)['link']['connects']} after the server came back, not 2")
    wait_until(lambda: all(n["presented_frame"] > m["presented_frame"] for n, m in zip(status(base)["nodes"], down_2["nodes"])), 30,
               "new frames on every node after the reconnect")
    print("page: link shown up again; connects 2; the nodes show new frames", flush=True)
    browser.close()
    browser = None

    # Ten wrong tokens in a minute lock this address out (429), the right one still passes. Earlier wrong
    # tokens of this run may count too, so the 429 comes at the 11th try at the latest.
    codes = [request(base + "/status", token=f"guess {i}")[0] for i in range(11)]
    check(codes[-1] == 429 and set(codes) <= {401, 429}, f"11 wrong tokens answered {codes}")
    check(request(base + "/status", token=None)[0] == 429, "no token from a locked-out address is not 429")
    check(request(base + "/status")[0] == 200, "the right token from a locked-out address is refused")
    print(f"wrong tokens: {codes.count(401)} answered 401, then 429; the right token 200", flush=True)
    check(not any(TOKEN in line or "0123456789" in line for line in job.log), "the token appears in the job's log")

    start = time.monotonic()
    code = job.stop(timeout=30)
    took = time.monotonic() - start
    check(code == 0, f"hrr-launch exited {code}")
    check(took < 8, f"the job took {took:.1f} s to stop")
    check(any("to rank 0" in line for line in job.log), "hrr-launch did not say it relayed the signal")
    print(f"stopped in {took:.1f} s, hrr-launch exited {code}", flush=True)
    said = "\n".join(notifications)
    check("READY=1" in said, "no READY=1 on NOTIFY_SOCKET")
    check(said.count("WATCHDOG=1") >= 5, f"{said.count('WATCHDOG=1')} watchdog pings in the run (every second at a 2 s watchdog)")
    check("STATUS=link up" in said, "no STATUS= line with the link up")
    check("STOPPING=1" in said, "no STOPPING=1 at the stop")
    print(f"systemd notify: READY, {said.count('WATCHDOG=1')} watchdog pings, STATUS, STOPPING", flush=True)
finally:
    if browser:
        browser.close()
    if job:
        job.stop()  # hrr-launch relays the stop; should it not end, killing it takes mpirun along
    stop_process(server)

if problems:
    print("".join(job.log[-40:]) if job else "")
    raise SystemExit(f"{len(problems)} problem(s): " + "; ".join(problems) + f" (work directory kept: {work})")
shutil.rmtree(work, ignore_errors=True)
print("operations job: ok")
