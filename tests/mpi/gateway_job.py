#!/usr/bin/env python3
"""The gateway as CONFIG.md §1 starts it: `mpirun -n 1 hrr-gateway --config F : -n 2 NODE`,
against hrr-render-server on loopback. Frames reach both nodes whole; SIGTERM to
rank 0 says BYE to the remote and stop to every node, and mpirun exits 0 within 5 s.

With `idle` as a fifth argument the head stands still instead: after its frame the job must
cost close to no CPU on any rank (Open MPI's blocking calls would spin; ours back off).

With `agents` (or `agents:METHOD`, a display.reprojection), NODE is hrr-displaynode itself: both nodes swap in lockstep at display.rate_hz,
show the same frame at every tick (their swap logs, joined on the tick, say so), and write a
snapshot of each screen when the job stops.

With `agents-still:METHOD`, the same with a still head and the remote's views at the screens' full size: once
the one frame a still head needs is shown, each display node presents its images again without drawing them
(their pose and frame are unchanged), so it costs close to no CPU, and its log counts those swaps.

With `agents-still-gl:METHOD`, the still job runs twice, with display.backend `offscreen` (the CPU) and `gl` (the GPU,
headless; llvmpipe where there is no GPU): each screen's snapshot from the GPU is the CPU's within 2 levels in at
least 99.5 % of its pixels.

With `agents-gl:METHOD`, the moving-head job of `agents:METHOD` with display.backend `gl`: besides lockstep, each
node uploads the frames to the GPU ahead, as they complete, on its upload thread (its log says how many).

With `dtrack`, the head is tracked: ART DTrack ASCII datagrams over real UDP to the
gateway's tracking port move it (each move a new request), and a datagram that does not
parse and one whose rotation is not a rotation are dropped; /status counts all of them.

usage: gateway_job.py MPIRUN HRR-GATEWAY HRR-RENDER-SERVER NODE [idle|dtrack|agents[:METHOD]|agents-gl:METHOD|agents-still[-gl]:METHOD]"""
import json
import os
import shutil
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from render_server import server_log, start_render_server  # noqa: E402

mpirun, gateway, render_server, node = sys.argv[1:5]
mode = sys.argv[5] if len(sys.argv) > 5 else "sway"
idle = mode == "idle"
# agents[:METHOD[+local]]: hrr-displaynode with display.reprojection METHOD (asis unless given); +local adds
# local content (a magenta square between the viewer and the left screen) and the menu
still = mode.startswith("agents-still")
compare_gl = mode.startswith("agents-still-gl")
backend = "gl" if mode.startswith("agents-gl:") else "offscreen"
reprojection = mode.split(":", 1)[1] if mode.startswith(("agents:", "agents-gl:", "agents-still:", "agents-still-gl:")) else "asis"
local = reprojection.endswith("+local")
reprojection = reprojection.removesuffix("+local")
mode = "agents" if mode.startswith("agents") else mode
LOCAL_COLOR = [0.9, 0.1, 0.9]


def start_server():
    return start_render_server(render_server)


def children_named(parent, name):
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{pid}/comm") as f:
                comm = f.read().strip()
        except OSError:
            continue
        if int(fields[1]) == parent and comm == name[:15]:
            found.append(int(pid))
    return found


def main():
    server, port = start_server()
    work = tempfile.mkdtemp(prefix="hrr-gateway-job-")
    config = {
        "version": 1,
        "remote": {"role": "connect", "address": f"127.0.0.1:{port}", "reconnect_ms": [50, 500]},
        # No lossless refresh (views.refresh): a still head's one frame is what these jobs count and compare.
        "views": {"layout": "screens", "scale": 1.0 if still else 0.2, "refresh": False},
        # The render server's scene in front of the two screens, where a viewer at the origin sees it.
        "scene": {"to_room": [2.5, 0, 0, 0, 0, 2.5, 0, 0, 0, 0, 2.5, 0, 0, 1.2, -3, 1]},
        "tracking": tracking_config(),
        "display": {"rate_hz": 30, "reprojection": reprojection, "backend": backend, "swap_log": os.path.join(work, "swaps-{rank}.csv"),
                    "snapshot_dir": os.path.join(work, "snapshots")} if mode == "agents" else {"rate_hz": 30},
        "nodes": [{"rank": 1}, {"rank": 2}],
        "screens": [
            {"name": "left", "node": 1, "size": [800, 800], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [0, 0, -1.5], "top_left": [-1.5, 3, -1.5]},
            {"name": "right", "node": 2, "size": [800, 800], "bottom_left": [0, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [0, 3, -1.5]},
        ],
        "status": {"listen": "127.0.0.1:0"},
    }
    if local:
        # 1 m ahead, left of the middle, at eye height: nearer than the remote's scene, within the left screen.
        with open(os.path.join(work, "square.obj"), "w") as f:
            f.write("v -0.8 1.2 -1\nv -0.3 1.2 -1\nv -0.3 1.8 -1\nv -0.8 1.8 -1\nf 1 2 3 4\n")
        config["local_content"] = [{"mesh": "square.obj", "color": LOCAL_COLOR}]
        config["display"]["menu"] = True
    path = os.path.join(work, "cluster.json")
    with open(path, "w") as f:
        json.dump(config, f)
    node_command = [node, "--config", path] if mode == "agents" else [node]
    job = subprocess.Popen([mpirun, "--allow-run-as-root", "--oversubscribe", "-n", "1", gateway, "--config", path, ":", "-n", "2", *node_command],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        status = read_status(job)
        if idle:
            time.sleep(2)  # the one frame a still head needs
            check_idle_cpu(job.pid)
        elif still:
            wait_for_presented_frame(status)  # the one frame a still head needs, decoded and drawn
            time.sleep(1.5)  # and drawn once more for the report's hole fraction
            # Presenting again (no copy), the barrier and the status page's images cost a node about 3 % here; drawing its 800²
            # screens again at 30 Hz would cost 19–31 %. A CPU-use figure is judged on the release build only
            # (label cpu_use); the GPU's job runs under ASan too, so it leaves the figure out.
            if not compare_gl:
                check_idle_cpu(job.pid, "hrr-displaynode", limit=0.12)
        elif mode == "dtrack":
            check_dtrack(status)
        else:
            time.sleep(3)  # frames flow while the head sways
            check_status(status)
        ranks = children_named(job.pid, "hrr-gateway")
        if not ranks:
            raise SystemExit("no hrr-gateway process under mpirun")
        os.kill(ranks[0], signal.SIGTERM)
        start = time.monotonic()
        rest, _ = job.communicate(timeout=15)
        out = rest
        took = time.monotonic() - start
        print(out)
        if job.returncode != 0:
            raise SystemExit(f"mpirun exited {job.returncode}")
        if took > 5:
            raise SystemExit(f"the job took {took:.1f} s to stop (5 s at most)")
        if mode == "agents":
            check_agents(work, took_running=3.0, rate_hz=30)
            if still:
                check_unchanged_images_not_drawn(out)
        else:
            for rank in (1, 2):
                match = re.search(rf"node {rank}: frames (\d+) whole (\d+) ticks (\d+) errors 0 stopped 1", out)
                if not match or int(match.group(1)) < (1 if idle else 2):
                    raise SystemExit(f"node {rank} did not get frames: {match.group(0) if match else 'no summary'}")
        if "BYE" not in server_log(server):
            raise SystemExit("the render server did not hear BYE")
        if backend == "gl" and "reprojecting on the GPU" not in out:
            raise SystemExit("the nodes did not say they reproject on the GPU")
        if backend == "gl" and not still:
            check_uploads_ahead(out)
        # The test passes on "mpirun exited 0" (CTest's pass pattern): with two runs, only the last line may say it.
        ended = "mpirun ended well" if compare_gl else "mpirun exited 0"
        print(f"gateway job ({mode}, {backend}): frames reached both nodes whole; stopped in {took:.2f} s; {ended}")
        return work
    finally:
        if job.poll() is None:
            job.kill()
        server.terminate()
        server.wait()


def png_pixels(path):
    """Width, height and RGBA rows of an 8-bit RGBA PNG, non-interlaced (as our writer makes them)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            if body[8] != 8 or body[9] != 6 or body[12] != 0:
                raise SystemExit(f"{path}: not 8-bit RGBA non-interlaced")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride, rows, previous = zlib.decompress(idat), width * 4, [], bytearray(width * 4)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            left = line[i - 4] if i >= 4 else 0
            up, up_left = previous[i], previous[i - 4] if i >= 4 else 0
            if kind == 1:
                line[i] = (line[i] + left) & 255
            elif kind == 2:
                line[i] = (line[i] + up) & 255
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - up_left
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - up_left)
                line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else up_left)) & 255
        rows.append(bytes(line))
        previous = line
    return width, height, rows


def check_agents(work, took_running, rate_hz):
    """Both display nodes: lockstep swaps showing one frame at each tick, and a snapshot of every screen."""
    logs = {}
    for rank in (1, 2):
        with open(os.path.join(work, f"swaps-{rank}.csv")) as f:
            lines = f.read().splitlines()
        if not lines or lines[0] != "swap,tick,frame_id,timestep,presented_ns":
            raise SystemExit(f"rank {rank}'s swap log has no header: {lines[:1]}")
        logs[rank] = {int(row.split(",")[1]): int(row.split(",")[2]) for row in lines[1:]}
    common = sorted(set(logs[1]) & set(logs[2]))
    if len(common) < 0.6 * took_running * rate_hz:
        raise SystemExit(f"only {len(common)} ticks swapped on both nodes in about {took_running:.0f} s at {rate_hz} Hz")
    differ = [t for t in common if logs[1][t] != logs[2][t]]
    if differ:
        raise SystemExit(f"the nodes showed different frames at {len(differ)} of {len(common)} ticks, e.g. tick {differ[0]}: "
                         f"{logs[1][differ[0]]} and {logs[2][differ[0]]}")
    shown = max(logs[1][t] for t in common)
    if shown < (1 if still else 2):
        raise SystemExit(f"the nodes showed no remote frame past {shown}")
    for screen in ("left", "right"):
        png = os.path.join(work, "snapshots", f"{screen}.png")
        width, height, rows = png_pixels(png)
        if (width, height) != (800, 800):
            raise SystemExit(f"{png}: {width}x{height}, not the screen's 800x800")
        corner = rows[0][0:4]  # background: the scene does not reach the screens' corners
        geometry = sum(1 for y in range(0, height, 8) for x in range(0, width, 8) if rows[y][4 * x:4 * x + 4] != corner)
        if geometry < 0.02 * (width // 8) * (height // 8):
            raise SystemExit(f"{png}: the remote's geometry is not on the screen ({geometry} samples differ from the background)")
        if local and screen == "left":
            # Lit from the eye, the square keeps its hue: red and blue high, green low.
            magenta = sum(1 for y in range(0, height, 8) for x in range(0, width, 8)
                          if rows[y][4 * x] > 120 and rows[y][4 * x + 1] < 60 and rows[y][4 * x + 2] > 120)
            if magenta < 0.02 * (width // 8) * (height // 8):
                raise SystemExit(f"{png}: the local content is not on the screen ({magenta} magenta samples)")
    print(f"display nodes ({reprojection}{' with local content and the menu' if local else ''}): {len(common)} ticks swapped on both, the same frame at every one (up to frame {shown}); snapshots written")


def check_uploads_ahead(out):
    """Each node's log: the frames it uploaded to the GPU ahead and drew from those uploads, and the views its
    frame loop uploaded itself."""
    for rank in (1, 2):
        match = re.search(rf"rank {rank}: GPU uploads: (\d+) frame\(s\) uploaded ahead \((\d+) drawn, (\d+) replaced by a newer before their "
                          rf"upload, (\d+) failed\), (\d+) view\(s\) uploaded at the eye", out)
        if not match:
            raise SystemExit(f"rank {rank} did not say what it uploaded to the GPU")
        ahead, drawn, replaced, failed, at_eye = (int(g) for g in match.groups())
        if failed or drawn < 2 or "no uploads ahead after" in match.string[match.end():match.end() + 30]:
            raise SystemExit(f"rank {rank}: {ahead} frames uploaded ahead, {drawn} drawn from them, {failed} failed "
                             "(at least 2 drawn and none failed expected)")
        # A node of the `screens` layout draws one view a frame: at the eye, only frames not uploaded ahead.
        if at_eye > max(2, ahead - drawn + 2):
            raise SystemExit(f"rank {rank}: {at_eye} views uploaded at the eye, with {drawn} of {ahead} frames drawn from uploads ahead")
        print(f"rank {rank}: {ahead} frames uploaded ahead, {drawn} drawn from them ({replaced} replaced), {at_eye} views uploaded at the eye")


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


TRACKING_PORT = free_udp_port() if mode == "dtrack" else 0


def tracking_config():
    if idle or still:
        return {"source": "static"}
    if mode == "dtrack":
        return {"source": "dtrack", "port": TRACKING_PORT, "bind": "127.0.0.1", "head_body": 0}
    return {"source": "scripted", "script": {"path": "sway", "period_s": 2, "radius_m": 0.2}}


def dtrack_datagram(frame, x_mm, rotation="1 0 0 0 1 0 0 0 1"):
    """One DTrack2 ASCII frame: body 0 at (x, 1700, 0) mm, quality 1."""
    return f"fr {frame}\r\nts {frame / 60:.6f}\r\n6d 1 [0 1.000][{x_mm:.1f} 1700.0 0.0 0 0 0][{rotation}]\r\n".encode()


def status_of(url):
    with urllib.request.urlopen(url, timeout=5) as reply:
        return json.load(reply)


def check_dtrack(url):
    """Moves the tracked head over real UDP, with two bad datagrams among the good ones."""
    time.sleep(1)  # the first frame, for the untracked head
    before = status_of(url)["frames"]["requested"]
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    good = 0
    for i in range(30):
        sender.sendto(dtrack_datagram(i, 20.0 * i), ("127.0.0.1", TRACKING_PORT))  # 2 cm a step
        good += 1
        time.sleep(1 / 30)
    sender.sendto(b"6d 1 [0 1.000][not numbers]", ("127.0.0.1", TRACKING_PORT))
    sender.sendto(dtrack_datagram(99, 0.0, "2 0 0 0 1 0 0 0 1"), ("127.0.0.1", TRACKING_PORT))  # scaled, not a rotation
    sender.close()
    time.sleep(1)
    status = status_of(url)
    tracking, frames = status["tracking"], status["frames"]
    problems = []
    if tracking["datagrams"] != good + 2:
        problems.append(f"{tracking['datagrams']} datagrams counted of {good + 2} sent")
    if tracking["dropped"] != 2:
        problems.append(f"{tracking['dropped']} dropped, not the 2 bad ones")
    if frames["requested"] < before + 5:
        problems.append(f"the moving head asked for {frames['requested'] - before} new views")
    if problems:
        raise SystemExit("tracking over UDP: " + "; ".join(problems))
    print(f"tracking over UDP: {tracking['datagrams']} datagrams, {tracking['dropped']} dropped, "
          f"{frames['requested'] - before} requests for the moving head")


def read_status(job):
    """The status URL the gateway logs when it is up."""
    deadline = time.monotonic() + 30
    seen = []
    while time.monotonic() < deadline:
        line = job.stdout.readline()
        seen.append(line)
        match = re.search(r"status page on (http://[^ /]+)/", line)
        if match:
            return match.group(1) + "/status"
    raise SystemExit("the gateway did not say where its status is: " + "".join(seen))


def check_status(url):
    with urllib.request.urlopen(url, timeout=5) as reply:
        status = json.load(reply)
    link, frames, nodes = status["link"], status["frames"], status["nodes"]
    problems = []
    if link["state"] != "up" or link["connects"] != 1 or link["bytes_in"] <= 0:
        problems.append(f"link {link}")
    if frames["complete"] < 2 or frames["requested"] < frames["complete"] or frames["received"] < frames["complete"]:
        problems.append(f"frames {frames}")
    if [n["rank"] for n in nodes] != [1, 2] or any(n["frames_sent"] < 1 or n["tiles_sent"] < 1 for n in nodes):
        problems.append(f"nodes {nodes}")
    if nodes and nodes[0]["screens"] != ["left"]:
        problems.append(f"node 1's screens {nodes[0]['screens']}")
    for key in ("uptime_s", "layout", "latency_ms", "tiles", "tracking"):
        if key not in status:
            problems.append(f"no {key}")
    if problems:
        raise SystemExit("/status: " + "; ".join(problems))
    print(f"/status: {frames['complete']} frames complete, {link['bytes_in']} bytes in, latency p50 {status['latency_ms']['p50']:.1f} ms")


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def check_idle_cpu(mpirun_pid, node="recording_node", limit=0.05):
    ranks = children_named(mpirun_pid, "hrr-gateway") + children_named(mpirun_pid, node)
    before = {pid: cpu_seconds(pid) for pid in ranks}
    window = 3.0
    time.sleep(window)
    used = {pid: cpu_seconds(pid) - before[pid] for pid in ranks}
    shares = ", ".join(f"{100 * u / window:.1f} %" for u in used.values())
    print(f"idle job: CPU of each rank over {window:.0f} s: {shares} (at most {100 * limit:.0f} % each)")
    if len(ranks) != 3 or any(u / window > limit for u in used.values()):
        raise SystemExit(f"an idle rank spins: {shares}")


def wait_for_presented_frame(status, limit=20.0):
    """Until every node reports (about once a second) that it presents a remote frame."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        nodes = status_of(status).get("nodes", [])
        if len(nodes) == 2 and all(n.get("presented_frame", 0) >= 1 for n in nodes):
            return
        time.sleep(0.2)
    raise SystemExit(f"the nodes did not present a frame within {limit:.0f} s")


def check_unchanged_images_not_drawn(out):
    """Each node's last words: most of its swaps presented the images it had drawn, not drawn again, and its
    screens went to the status page once they showed the frame, not again every 2 s (the job runs 6 s or more)."""
    for rank in (1, 2):
        match = re.search(rf"rank {rank}: stopped after (\d+) swaps \((\d+) late, (\d+) of an unchanged image, (\d+) round\(s\) of images", out)
        if not match:
            raise SystemExit(f"rank {rank} did not say how many swaps showed an unchanged image")
        swaps, unchanged, rounds = int(match.group(1)), int(match.group(3)), int(match.group(4))
        if unchanged < 0.5 * swaps:
            raise SystemExit(f"rank {rank}: only {unchanged} of {swaps} swaps of a still head reused the images drawn")
        if not 1 <= rounds <= 2:
            raise SystemExit(f"rank {rank}: {rounds} rounds of screen images for a still head (1 or 2: before and once it shows the frame)")
        print(f"rank {rank}: {unchanged} of {swaps} swaps presented the images drawn before; {rounds} round(s) of images for the status page")


def compare_snapshots(cpu_work, gpu_work, levels=2, share=0.995):
    """Each screen's snapshot from the GPU against the CPU's: the same size, and within `levels` in every channel
    in at least `share` of the pixels."""
    for screen in ("left", "right"):
        cw, ch, cpu = png_pixels(os.path.join(cpu_work, "snapshots", f"{screen}.png"))
        gw, gh, gpu = png_pixels(os.path.join(gpu_work, "snapshots", f"{screen}.png"))
        if (cw, ch) != (gw, gh):
            raise SystemExit(f"{screen}: the GPU's snapshot is {gw}x{gh}, the CPU's {cw}x{ch}")
        differ = sum(1 for y in range(ch) for x in range(cw)
                     if max(abs(a - b) for a, b in zip(cpu[y][4 * x:4 * x + 4], gpu[y][4 * x:4 * x + 4])) > levels)
        if differ > (1 - share) * cw * ch:
            raise SystemExit(f"{screen}: {differ} of {cw * ch} pixels differ by more than {levels} between the GPU and the CPU")
        print(f"{screen}: the GPU's snapshot is the CPU's within {levels} levels but for {differ} of {cw * ch} pixels")


if __name__ == "__main__":
    # A run that failed raised before this: its work directory stays, for whoever looks.
    if compare_gl:
        works = []
        for backend in ("offscreen", "gl"):
            works.append(main())
        compare_snapshots(*works)
        print("mpirun exited 0 twice: the GPU's screens are the CPU's")
    else:
        works = [main()]
    for work in works:
        shutil.rmtree(work, ignore_errors=True)
