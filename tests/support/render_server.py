"""hrr-render-server for tests that drive whole jobs: started on loopback, its port read from the
line it logs when it is ready."""
import collections
import re
import subprocess
import threading
import time


def drain_in_background(stream, keep=2000):
    """Reads what a helper process still writes to a pipe, so that a long run never blocks it on a full
    pipe. Returns (thread, lines): the last `keep` lines, for a check that reads the log at the end
    (join the thread once the process has ended)."""
    lines = collections.deque(maxlen=keep)
    thread = threading.Thread(target=lambda: lines.extend(stream), daemon=True)
    thread.start()
    return thread, lines


def server_log(server, timeout=10):
    """Stops a server from start_render_server and returns what it logged after it was ready."""
    stop_process(server, timeout)
    thread, lines = server.drained
    thread.join(timeout=5)
    return "".join(lines)


def start_render_server(binary, port=0, threads=1):
    """(process, port): the server listening on 127.0.0.1:port (0: the kernel's choice); threads None: all cores."""
    threads_flag = [] if threads is None else ["--threads", str(threads)]
    server = subprocess.Popen([binary, "--listen", f"127.0.0.1:{port}", *threads_flag], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = server.stderr.readline()
        if not line and server.poll() is not None:
            break
        match = re.search(r"listening on [^ ]*:(\d+)", line)
        if match:
            server.drained = drain_in_background(server.stderr)
            return server, int(match.group(1))
    server.kill()
    raise SystemExit("the render server did not start")


def start_link_relay(binary, target_port, *options):
    """(process, port): hrr-link-relay on a free loopback port, carrying to 127.0.0.1:target_port with its
    options (--delay-ms, --rate-mbit, --cut-ms); its port read from the line it logs when it listens."""
    relay = subprocess.Popen([binary, "--listen", "127.0.0.1:0", "--connect", f"127.0.0.1:{target_port}", *options],
                             stderr=subprocess.PIPE, text=True)
    line = relay.stderr.readline()
    match = re.search(r"relay listening on [^ ]*:(\d+)", line)
    if not match:
        relay.kill()
        raise SystemExit(f"the relay did not start: {line}")
    relay.drained = drain_in_background(relay.stderr)
    return relay, int(match.group(1))


def stop_process(process, timeout=10):
    """SIGTERM, then SIGKILL if it has not ended within `timeout`: a test or bench never leaves it running."""
    if process is None or process.poll() is not None:
        return
    process.terminate()
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=10)
