#!/usr/bin/env python3
"""Replicas sharing one Valkey/Redis server, on this machine, release build.

1. Cold against shared hit: for each of SITES new sites, replica A computes it
   (`POST /transfer-mobility/predict`, TM_L at 8/16/32 m over the profile's bands, five
   frequencies per band as by default), then
   replica B answers it from the shared cache; medians and ranges of the client's latency.
2. Throughput for a fleet: FLEET new sites sent by CLIENTS concurrent clients spread over N
   replicas (N = 1, 2, 3, each with --workers 2/N rounded up), sites per second of wall time,
   then the same fleet again (every site a shared hit on whichever replica gets it).

Usage: cargo build --release && python3 scripts/replicas-bench.py
Environment: TVI_VALKEY_SERVER (default: valkey-server or redis-server on the PATH),
SITES (10), FLEET (24), CLIENTS (4), REPLICAS ("1,2,3").
"""

import concurrent.futures
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import time
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "target", "release", "tvi-service")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(check, what, seconds=20.0):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            if check():
                return
        except OSError:
            pass
        time.sleep(0.01)
    sys.exit(f"{what} did not start")


def start_server(binary):
    port = free_port()
    process = subprocess.Popen(
        [binary, "--port", str(port), "--bind", "127.0.0.1", "--save", "", "--appendonly", "no"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )

    def pong():
        with socket.create_connection(("127.0.0.1", port), timeout=1) as s:
            s.sendall(b"PING\r\n")
            return s.recv(7) == b"+PONG\r\n"

    wait_for(pong, "the cache server")
    return process, port


def start_replica(cache_port, workers):
    port = free_port()
    process = subprocess.Popen(
        [BINARY, "serve", "--listen", f"127.0.0.1:{port}", "--workers", str(workers),
         "--warm-vehicle-model", "false", "--cache-url", f"redis://127.0.0.1:{cache_port}/0"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "RUST_LOG": "warn"},
    )
    base = f"http://127.0.0.1:{port}"
    wait_for(lambda: urllib.request.urlopen(base + "/readyz", timeout=1).status == 200, "a replica")
    return process, base


def site(i):
    """A site of its own: the nominal track with its own rail pad, medium soil."""
    return {"track": {"type": "ballasted", "railpad_stiffness_n_m": 1.05e8 + 1e6 * i},
            "distances_m": [8, 16, 32]}


def predict(base, body):
    request = urllib.request.Request(
        base + "/transfer-mobility/predict", data=json.dumps(body).encode(),
        headers={"content-type": "application/json"}, method="POST")
    started = time.perf_counter()
    with urllib.request.urlopen(request, timeout=120) as response:
        answer = json.load(response)
        assert response.status == 200
    return (time.perf_counter() - started) * 1e3, answer["cached"]


def summary(values):
    return f"median {statistics.median(values):.1f} ms ({min(values):.1f}–{max(values):.1f})"


def main():
    binary = os.environ.get("TVI_VALKEY_SERVER") or shutil.which("valkey-server") \
        or shutil.which("redis-server")
    if not binary:
        sys.exit("no valkey-server or redis-server: apt-get install redis-server")
    sites = int(os.environ.get("SITES", "10"))
    fleet = int(os.environ.get("FLEET", "24"))
    clients = int(os.environ.get("CLIENTS", "4"))
    replica_counts = [int(n) for n in os.environ.get("REPLICAS", "1,2,3").split(",")]
    print(f"server: {binary}; {os.cpu_count()} cores")

    server, cache_port = start_server(binary)
    try:
        a, a_base = start_replica(cache_port, 2)
        b, b_base = start_replica(cache_port, 2)
        cold, hit = [], []
        for i in range(sites):
            ms, cached = predict(a_base, site(i))
            assert not cached
            cold.append(ms)
            ms, cached = predict(b_base, site(i))
            assert cached
            hit.append(ms)
        print(f"cold on A ({sites} new sites): {summary(cold)}")
        print(f"the same sites on B, shared hits: {summary(hit)}")
        print(f"cold ÷ shared hit (medians): {statistics.median(cold) / statistics.median(hit):.0f}")
        for p in (a, b):
            p.kill()
            p.wait()
    finally:
        server.kill()
        server.wait()

    for n in replica_counts:
        server, cache_port = start_server(binary)
        replicas = [start_replica(cache_port, max(1, -(-2 // n))) for _ in range(n)]
        try:
            for label in ("cold", "again (shared hits)"):
                started = time.perf_counter()
                with concurrent.futures.ThreadPoolExecutor(clients) as pool:
                    results = list(pool.map(
                        lambda i: predict(replicas[i % n][1], site(1000 + i)), range(fleet)))
                wall = time.perf_counter() - started
                cached = sum(1 for _, c in results if c)
                print(f"{n} replica(s), {fleet} sites, {clients} clients, {label}: "
                      f"{wall:.2f} s, {fleet / wall:.1f} sites/s, {cached} cached")
        finally:
            for p, _ in replicas:
                p.kill()
                p.wait()
            server.kill()
            server.wait()


if __name__ == "__main__":
    main()
