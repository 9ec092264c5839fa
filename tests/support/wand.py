"""A tracker as a test plays it: the head and the wand as JSON datagrams (CONFIG.md §4, §4a) at 100 Hz on a
thread of their own (a wand heard of no longer than tracking.timeout_ms is untracked). set() changes the
wand's pose, buttons or joystick and returns when the first datagram with them went."""
import json
import math
import socket
import threading
import time


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def translation(at):
    return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, *at, 1]


def pointing(tip, target):
    """A wand pose (16 numbers, column-major) with its tip at `tip` and its −z toward `target`."""
    d = [t - p for t, p in zip(target, tip)]
    length = math.sqrt(sum(v * v for v in d))
    z = [-v / length for v in d]
    up = [0, 1, 0] if abs(z[1]) < 0.99 else [1, 0, 0]
    x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]]
    xl = math.sqrt(sum(v * v for v in x))
    x = [v / xl for v in x]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
    return [*x, 0, *y, 0, *z, 0, *tip, 1]


class Wand:
    def __init__(self, port, head, wand_at):
        self.port, self.head = port, translation(head)
        self.pose, self.buttons, self.axes = translation(wand_at), 0, [0.0, 0.0]
        self.stopped, self.changed_at = False, None
        self.lock = threading.Lock()
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def datagram(self):
        return json.dumps({"head": self.head, "wand": {"pose": self.pose, "buttons": self.buttons, "axes": self.axes}}).encode()

    def run(self):
        while not self.stopped:
            with self.lock:
                self.socket.sendto(self.datagram(), ("127.0.0.1", self.port))
                if self.changed_at is None:
                    self.changed_at = time.monotonic()
            time.sleep(0.01)

    def set(self, pose=None, buttons=None, axes=None):
        with self.lock:
            if pose is not None:
                self.pose = pose
            if buttons is not None:
                self.buttons = buttons
            if axes is not None:
                self.axes = axes
            self.changed_at = None
        while True:
            with self.lock:
                if self.changed_at is not None:
                    return self.changed_at
            time.sleep(0.001)

    def push(self, forward):
        """The joystick forward by `forward` (−1…1)."""
        return self.set(axes=[0.0, forward])

    def stop(self):
        self.stopped = True
        self.thread.join()
