"""Probes of error answers to hostile CSV bodies, bounded in time.

Starts `target/release/tvi-service` on a free loopback port, posts each body once, and prints
per case the status, the answer's size, the server's CPU seconds for it and its peak RSS so far
(VmHWM), and whether `/healthz` answered meanwhile. Each request waits at most 120 s; the whole
run takes about a minute. Run: `cargo build --release && python3 scripts/probe_error_sizes.py`.
"""
import subprocess
import threading
import time
import urllib.error
import urllib.request

from probe_common import BINARY, cpu_seconds, free_port, peak_rss_mib

HEADER = "vehicle_id,source,measurement,frequency_hz,level_db,label\n"


def post(url, body, content_type="text/csv"):
    request = urllib.request.Request(url, data=body, headers={"content-type": content_type})
    try:
        with urllib.request.urlopen(request, timeout=120) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def label_conflicts(n):
    rows = "".join(f"A,force_density,,10,60,x{i}\n" for i in range(n))
    return (HEADER + "A,force_density,,10,60," + "L" * (1 << 20) + "\n" + rows).encode()


CASES = [
    ("1 MB label, 300 conflicting rows (/tvi)", "/tvi", lambda: label_conflicts(300)),
    ("1 MB label, 2000 conflicting rows (/tvi)", "/tvi", lambda: label_conflicts(2000)),
    ("33.5 MB of ',,,,,' rows (/tvi)", "/tvi", lambda: (HEADER + ",,,,,\n" * 5_580_000).encode()),
    ("5 MB header (/tvi)", "/tvi",
     lambda: ("vehicle_id,source,measurement,frequency_hz,level_db," + "c" * (5 << 20) + "\n").encode()),
    ("5 MB cell (/tvi)", "/tvi",
     lambda: (HEADER + "A,force_density,,10," + "9" * (5 << 20) + "x,\n").encode()),
    ("33.5 MB of 0x01 bytes (/spectra/time-history)", "/spectra/time-history?sampling_rate_hz=1000",
     lambda: b"\x01" * 33_500_000),
]


def main():
    port = free_port()
    binary = BINARY
    server = subprocess.Popen([binary, "--listen", f"127.0.0.1:{port}"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            try:
                urllib.request.urlopen(base + "/readyz", timeout=1)
                break
            except Exception:
                time.sleep(0.1)
        print("| case | body | status | answer | server CPU-s | peak RSS so far | /healthz meanwhile |")
        print("|---|---:|---:|---:|---:|---:|---|")
        for name, path, make in CASES:
            body = make()
            health = []
            done = threading.Event()

            def watch():
                while not done.is_set():
                    started = time.monotonic()
                    try:
                        urllib.request.urlopen(base + "/healthz", timeout=5)
                        health.append(time.monotonic() - started)
                    except Exception:
                        health.append(float("inf"))
                    time.sleep(0.2)

            watcher = threading.Thread(target=watch)
            cpu = cpu_seconds(server.pid)
            watcher.start()
            status, answer = post(base + path, body)
            done.set()
            watcher.join()
            cpu = cpu_seconds(server.pid) - cpu
            worst = max(health) if health else 0.0
            print(f"| {name} | {len(body) / 1e6:.1f} MB | {status} | {len(answer) / 1e3:.1f} KB | "
                  f"{cpu:.2f} | {peak_rss_mib(server.pid):.0f} MiB | "
                  f"{len(health)} answered, slowest {worst * 1e3:.0f} ms |")
    finally:
        server.terminate()
        server.wait(timeout=40)


if __name__ == "__main__":
    main()
