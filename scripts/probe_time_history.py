"""Probes of the cost of time-history analyses of bodies near the 32 MiB limit.

Starts a fresh `target/release/tvi-service` (or the binary given as the first argument) on a free
loopback port for each case, so that the peak RSS (VmHWM, the process's peak so far) is the
case's own; posts the case's bodies (two cases post two at once), and prints per case the
statuses, the answers' sizes, the server's CPU seconds for the case, how long after the post the
server's CPU went idle (a worker that computes on after a 503 shows here), its peak RSS, and
whether `/healthz` answered meanwhile. Each request waits at most 60 s and the server at most
another 60 s to go idle; the whole run takes a few minutes.

Run: `cargo build --release && python3 scripts/probe_time_history.py [binary]`.
"""
import io
import random
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
import wave

from probe_common import BINARY, cpu_seconds, free_port, peak_rss_mib

ROUTE = "/spectra/time-history"
REQUEST_WAIT_S = 60
IDLE_WAIT_S = 60


def post(url, body, content_type):
    request = urllib.request.Request(url, data=body, headers={"content-type": content_type})
    try:
        with urllib.request.urlopen(request, timeout=REQUEST_WAIT_S) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()
    except Exception as error:  # a timeout or a closed connection
        return type(error).__name__, b""


def wav(bytes_per_sample, rate_hz, size_bytes, seed=1):
    """A mono PCM WAV of uniform noise of about `size_bytes`."""
    frames = (size_bytes - 44) // bytes_per_sample
    data = random.Random(seed).randbytes(frames * bytes_per_sample)
    out = io.BytesIO()
    with wave.open(out, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(bytes_per_sample)
        w.setframerate(rate_hz)
        w.writeframes(data)
    return out.getvalue()


def one_column_csv(rows):
    return b"value\n" + b"1\n0\n" * (rows // 2)


def time_value_csv(limit_bytes):
    """The longest `time_s,value` table (1 kHz) within `limit_bytes`."""
    parts, size, i = [b"time_s,value\n"], 13, 0
    while True:
        row = f"{i}e-3,{i % 7 - 3}\n".encode()
        if size + len(row) > limit_bytes:
            return b"".join(parts)
        parts.append(row)
        size += len(row)
        i += 1


LIMIT = 32 << 20
WAV_8 = lambda: wav(1, 127, 33_500_000)
WAV_16 = lambda seed=1: wav(2, 51_200, 16_700_000, seed)
CASES = [
    ("8-bit WAV, 127 Hz, whole, leq", [("?", WAV_8, "audio/wav")]),
    ("8-bit WAV, 127 Hz, passage, fast",
     [("?window=passage&time_weighting=fast", WAV_8, "audio/wav")]),
    ("16-bit WAV, 51.2 kHz, whole, leq", [("?", WAV_16, "audio/wav")]),
    ("one-column CSV, 16.7 M rows, 1 kHz",
     [("?sampling_rate_hz=1000", lambda: one_column_csv(16_700_000), "text/csv")]),
    ("time_s,value CSV, largest within 32 MiB, 1 kHz",
     [("?", lambda: time_value_csv(LIMIT), "text/csv")]),
    ("two 16-bit WAVs at once, 51.2 kHz, whole, leq",
     [("?", lambda: WAV_16(1), "audio/wav"), ("?", lambda: WAV_16(2), "audio/wav")]),
]


def wait_idle(pid):
    """Seconds until the server's CPU time stops growing (1 s without a tick), at most IDLE_WAIT_S."""
    started = time.monotonic()
    last, still_since = cpu_seconds(pid), time.monotonic()
    while time.monotonic() - started < IDLE_WAIT_S:
        time.sleep(0.25)
        now = cpu_seconds(pid)
        if now > last + 0.02:
            last, still_since = now, time.monotonic()
        elif time.monotonic() - still_since >= 1.0:
            break
    return still_since


def run_case(binary, name, posts):
    port = free_port()
    server = subprocess.Popen([binary, "--listen", f"127.0.0.1:{port}"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(600):
            try:
                urllib.request.urlopen(base + "/readyz", timeout=1)
                break
            except Exception:
                time.sleep(0.1)
        bodies = [(query, make(), content_type) for query, make, content_type in posts]
        wait_idle(server.pid)  # start-up work done
        health, results = [], [None] * len(bodies)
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

        def send(i, query, body, content_type):
            results[i] = post(base + ROUTE + query, body, content_type)

        cpu = cpu_seconds(server.pid)
        posted = time.monotonic()
        watcher = threading.Thread(target=watch)
        watcher.start()
        senders = [threading.Thread(target=send, args=(i, *b)) for i, b in enumerate(bodies)]
        for s in senders:
            s.start()
        for s in senders:
            s.join()
        answered = time.monotonic() - posted
        idle = wait_idle(server.pid) - posted
        done.set()
        watcher.join()
        cpu = cpu_seconds(server.pid) - cpu
        worst = max(health) if health else 0.0
        statuses = " + ".join(str(status) for status, _ in results)
        sizes = " + ".join(f"{len(answer) / 1e3:.1f}" for _, answer in results)
        body_mb = " + ".join(f"{len(body) / 1e6:.1f}" for _, body, _ in bodies)
        print(f"| {name} | {body_mb} MB | {statuses} | {sizes} KB | {answered:.1f} s | "
              f"{idle:.1f} s | {cpu:.2f} | {peak_rss_mib(server.pid):.0f} MiB | "
              f"{len(health)} answered, slowest {worst * 1e3:.0f} ms |", flush=True)
    finally:
        server.terminate()
        server.wait(timeout=40)


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else BINARY
    print("| case | body | status | answer | answered after | CPU idle after | server CPU-s "
          "| peak RSS | /healthz meanwhile |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for name, posts in CASES:
        run_case(binary, name, posts)


if __name__ == "__main__":
    main()
