#!/usr/bin/env python3
"""hrr-render-server, stopped by SIGTERM while a display system is connected,
says BYE on the link before it exits 0. The peer here is written from
PROTOCOL.md alone (struct layouts by hand), independent of our C++ codec.

usage: says_bye_on_sigterm.py PATH/TO/hrr-render-server"""
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import time

HELLO, ERROR, BYE = 0x01, 0x02, 0x05


def message(kind, sequence, payload):
    return struct.pack("<4sBBHII", b"HRR1", 1, kind, 0, len(payload), sequence) + payload


def hello_payload():
    software = b"bye-test"
    return struct.pack("<BBHHII", 2, 0, 1, 1, 0x7F, 64 << 20) + struct.pack("<H", len(software)) + software


def read_messages(sock, deadline):
    """Every (type, payload) until the server closes or the deadline passes."""
    data, out = b"", []
    while time.monotonic() < deadline:
        sock.settimeout(max(0.05, deadline - time.monotonic()))
        try:
            chunk = sock.recv(65536)
        except socket.timeout:
            break
        if not chunk:
            break
        data += chunk
        while len(data) >= 16:
            magic, version, kind, flags, size, sequence = struct.unpack_from("<4sBBHII", data)
            if magic != b"HRR1" or version != 1:
                raise SystemExit(f"bad header from the server: {data[:16]!r}")
            if len(data) < 16 + size:
                break
            out.append((kind, data[16:16 + size]))
            data = data[16 + size:]
    return out


def main():
    server = subprocess.Popen([sys.argv[1], "--listen", "127.0.0.1:0"], stderr=subprocess.PIPE, text=True)
    try:
        port = None
        start = time.monotonic()
        while port is None and time.monotonic() - start < 30:
            line = server.stderr.readline()
            if not line:
                break
            match = re.search(r"listening on [^ ]*:(\d+)", line)
            if match:
                port = int(match.group(1))
        if port is None:
            raise SystemExit("the server never said where it listens")
        sock = socket.create_connection(("127.0.0.1", port), timeout=5)
        sock.sendall(message(HELLO, 0, hello_payload()))
        first = read_messages(sock, time.monotonic() + 1.0)
        if not first or first[0][0] != HELLO:
            raise SystemExit(f"expected the server's HELLO first, got {first[:1]}")
        server.send_signal(signal.SIGTERM)
        rest = read_messages(sock, time.monotonic() + 5.0)
        kinds = [k for k, _ in rest]
        if BYE not in kinds:
            raise SystemExit(f"no BYE after SIGTERM; the server sent types {kinds}")
        code = server.wait(timeout=5)
        if code != 0:
            raise SystemExit(f"the server exited {code}")
        print("BYE received; the server exited 0")
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()


if __name__ == "__main__":
    main()
