#!/usr/bin/env python3
"""Bounded load soak of artslam-server on loopback (issue 14): many clients at once for a few minutes, and the
adversarial requests of the hardening issue, while the server's RSS is sampled.

  tools/load_soak.py --server BUILD/server/artslam-server --drive DRIVE [--seconds 120] [--uploaders 4]
                     [--readers 8] [--exporters 2] [--slow 200] [--idle-sessions 60]

DRIVE is a KITTI-layout drive (artslam sim -o DRIVE). The script starts its own server on a free port with a
fresh store, then runs, all together: uploaders (each a session of the drive's scans, PUT in order, then
finish), region readers (points PCD/JSON of random boxes), exporters (whole-map PCD exports), slow sockets (a
header byte every 2 s) and, once, the attacks: 8 unauthenticated 64 MB PUT heads, a session expecting 10^8 scans
asked for its inventory and finish, and --idle-sessions sessions of one scan each. It prints p50/p99 latency and
errors per kind, and the server's RSS over time (min, max, at the end, after the idle sessions were released).
Standard library only.
"""
import argparse
import glob
import http.client
import json
import os
import random
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

TOKEN = "soak-token-0123456789"


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


class Stats:
    def __init__(self):
        self.lock = threading.Lock()
        self.times = {}
        self.errors = {}

    def add(self, kind, seconds, ok, status=None):
        with self.lock:
            self.times.setdefault(kind, []).append(seconds)
            if not ok:
                self.errors.setdefault(kind, {}).setdefault(str(status), 0)
                self.errors[kind][str(status)] += 1

    def report(self):
        lines = []
        for kind in sorted(self.times):
            t = sorted(self.times[kind])
            p = lambda q: 1000 * t[min(len(t) - 1, int(q * len(t)))]
            lines.append(f"{kind:10s} n={len(t):6d}  p50 {p(0.5):8.1f} ms  p99 {p(0.99):8.1f} ms  max {1000 * t[-1]:8.1f} ms"
                         f"  errors {self.errors.get(kind, {})}")
        return "\n".join(lines)


def request(port, method, path, body=None, headers=None, timeout=60):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    h = {"Authorization": "Bearer " + TOKEN}
    h.update(headers or {})
    c.request(method, path, body=body, headers=h)
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, data


def timed(stats, kind, fn, ok_statuses=(200, 201, 202, 204)):
    start = time.monotonic()
    try:
        status, _ = fn()
        stats.add(kind, time.monotonic() - start, status in ok_statuses, status)
        return status
    except Exception as e:  # a failed connection is an error of its kind
        stats.add(kind, time.monotonic() - start, False, type(e).__name__)
        return None


def uploader(port, scans, stamps, name, stats, stop):
    request(port, "POST", "/v1/maps", json.dumps({"name": "soak"}), {"Content-Type": "application/json"})
    request(port, "POST", "/v1/maps/soak/sessions", json.dumps({"name": name, "expected_scans": len(scans)}),
            {"Content-Type": "application/json"})
    for seq, (path, stamp) in enumerate(zip(scans, stamps)):
        if stop.is_set():
            return
        with open(path, "rb") as f:
            body = f.read()
        while True:
            status = timed(stats, "upload", lambda: request(port, "PUT", f"/v1/maps/soak/sessions/{name}/scans/{seq}?stamp={stamp}",
                                                            body, {"Content-Type": "application/x-kitti-bin"}),
                           ok_statuses=(200, 201, 429, 503))
            if status in (429, 503):
                time.sleep(0.5)
                continue
            break
    timed(stats, "finish", lambda: request(port, "POST", f"/v1/maps/soak/sessions/{name}/finish", "{}",
                                           {"Content-Type": "application/json"}))


def reader(port, stats, stop):
    while not stop.is_set():
        x, y = random.uniform(-150, 150), random.uniform(-150, 150)
        fmt = random.choice(["pcd", "json"])
        path = f"/v1/maps/soak/points?bbox={x - 30},{y - 30},{x + 30},{y + 30}&voxel=0.5&format={fmt}"
        timed(stats, "region", lambda: request(port, "GET", path), ok_statuses=(200, 404, 409, 503))
        time.sleep(0.05)


def exporter(port, stats, stop):
    while not stop.is_set():
        timed(stats, "export", lambda: request(port, "GET", "/v1/maps/soak/export?format=pcd&voxel=0.2", timeout=300),
              ok_statuses=(200, 404, 409, 503))
        time.sleep(1.0)


def slow_sockets(port, count, stop):
    socks = []
    for _ in range(count):
        s = socket.create_connection(("127.0.0.1", port))
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ")
        socks.append(s)
    while not stop.is_set():
        for s in socks:
            try:
                s.sendall(b"a")
            except OSError:
                pass
        stop.wait(2.0)
    for s in socks:
        s.close()


def attacks(port, stats, idle_sessions, scan):
    # Bodies announced and never sent, without a token.
    socks = []
    for i in range(8):
        s = socket.create_connection(("127.0.0.1", port))
        s.sendall(f"PUT /v1/maps/soak/sessions/a{i}/scans/0?stamp=0 HTTP/1.1\r\nHost: x\r\nContent-Length: 67108864\r\n\r\n".encode())
        socks.append(s)
    for s in socks:
        s.settimeout(5)
        stats.add("unauth64M", 0, s.recv(100).startswith(b"HTTP/1.1 401"), "no 401")
        s.close()
    # A session that expects 10^8 scans and holds one.
    request(port, "POST", "/v1/maps", json.dumps({"name": "attack"}), {"Content-Type": "application/json"})
    request(port, "POST", "/v1/maps/attack/sessions", json.dumps({"name": "long", "expected_scans": 100000000}),
            {"Content-Type": "application/json"})
    request(port, "PUT", "/v1/maps/attack/sessions/long/scans/0?stamp=0", scan, {"Content-Type": "application/x-kitti-bin"})
    timed(stats, "inventory", lambda: request(port, "GET", "/v1/maps/attack/sessions/long/scans"))
    timed(stats, "finish1e8", lambda: request(port, "POST", "/v1/maps/attack/sessions/long/finish", "{}",
                                              {"Content-Type": "application/json"}), ok_statuses=(409,))
    # Many sessions of one scan each.
    for i in range(idle_sessions):
        request(port, "POST", "/v1/maps/attack/sessions", json.dumps({"name": f"idle{i}"}), {"Content-Type": "application/json"})
        timed(stats, "idle-scan", lambda: request(port, "PUT", f"/v1/maps/attack/sessions/idle{i}/scans/0?stamp=0", scan,
                                                  {"Content-Type": "application/x-kitti-bin"}))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True)
    ap.add_argument("--drive", required=True)
    ap.add_argument("--seconds", type=float, default=120)
    ap.add_argument("--uploaders", type=int, default=4)
    ap.add_argument("--readers", type=int, default=8)
    ap.add_argument("--exporters", type=int, default=2)
    ap.add_argument("--slow", type=int, default=200)
    ap.add_argument("--idle-sessions", type=int, default=60)
    ap.add_argument("--idle-release-s", type=int, default=20)
    a = ap.parse_args()

    scans = sorted(glob.glob(os.path.join(a.drive, "**", "velodyne_points", "data", "*.bin"), recursive=True))
    if not scans:
        sys.exit(f"{a.drive}: no velodyne_points/data/*.bin")
    stamps = [0.1 * i for i in range(len(scans))]
    work = tempfile.mkdtemp(prefix="artslam_load_")
    with open(os.path.join(work, "server.yaml"), "w") as f:
        f.write(f"workers:\n  idle_release_s: {a.idle_release_s}\n")
    env = dict(os.environ, ARTSLAM_TOKEN=TOKEN)
    server = subprocess.Popen([a.server, "-c", os.path.join(work, "server.yaml"), "--port", "0", "--store",
                               os.path.join(work, "maps.db"), "--workers", "2"],
                              stdout=subprocess.PIPE, stderr=open(os.path.join(work, "server.log"), "w"), env=env, text=True)
    line = server.stdout.readline()
    port = int(line.strip().rsplit(":", 1)[1])
    print(f"server pid {server.pid} on port {port}, work {work}, drive {a.drive} ({len(scans)} scans)")
    stats = Stats()
    stop = threading.Event()
    rss = []
    start = time.monotonic()

    def sample():
        while not stop.is_set():
            rss.append((time.monotonic() - start, rss_mb(server.pid)))
            stop.wait(1.0)

    threads = [threading.Thread(target=sample)]
    threads += [threading.Thread(target=uploader, args=(port, scans, stamps, f"drive{i}", stats, stop)) for i in range(a.uploaders)]
    threads += [threading.Thread(target=reader, args=(port, stats, stop)) for _ in range(a.readers)]
    threads += [threading.Thread(target=exporter, args=(port, stats, stop)) for _ in range(a.exporters)]
    threads += [threading.Thread(target=slow_sockets, args=(port, a.slow, stop))]
    with open(scans[0], "rb") as f:
        first_scan = f.read()
    threads += [threading.Thread(target=attacks, args=(port, stats, a.idle_sessions, first_scan))]
    for t in threads:
        t.start()

    def healthz():
        while not stop.is_set():
            timed(stats, "healthz", lambda: request(port, "GET", "/healthz", timeout=10))
            stop.wait(0.5)

    h = threading.Thread(target=healthz)
    h.start()
    time.sleep(a.seconds)
    stop.set()
    for t in threads + [h]:
        t.join()
    metrics = request(port, "GET", "/metrics")[1].decode()
    held = [l for l in metrics.splitlines() if l.startswith("artslam_sessions_held") or l.startswith("artslam_pipelines_released")]
    server.terminate()
    server.wait(60)
    values = [m for _, m in rss]
    print(stats.report())
    print(f"RSS MB: start {values[0]:.0f}, min {min(values):.0f}, max {max(values):.0f}, median {statistics.median(values):.0f}, "
          f"end {values[-1]:.0f}  (samples every 1 s over {a.seconds:.0f} s)")
    print("RSS MB over time: " + " ".join(f"{t:.0f}s:{m:.0f}" for t, m in rss[:: max(1, len(rss) // 20)]))
    print(" ".join(held))


if __name__ == "__main__":
    main()
