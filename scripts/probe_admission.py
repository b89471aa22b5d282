"""Probes of reservations, cost estimates and admission, bounded.

Starts `target/release/tvi-service` (or $TVI_BINARY) on a free loopback port per case, runs the
case, and prints one table row per case: what was sent, what the hostile or costly request got,
the server's CPU seconds and peak RSS for the case, and whether genuine requests were served
meanwhile. Every request waits at most 60 s; the whole run takes about two minutes.
Run: `cargo build --release && python3 scripts/probe_admission.py`.
"""
import json
import socket
import statistics
import subprocess
import threading
import time
import urllib.error
import urllib.request

from probe_common import BINARY, cpu_seconds, free_port, peak_rss_mib

BANDS = [1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80,
         100, 125, 160, 200, 250]


def request(url, body=None, headers=None, timeout=60):
    data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
    req = urllib.request.Request(url, data=data, headers={"content-type": "application/json",
                                                          **(headers or {})})
    started = time.monotonic()
    try:
        with urllib.request.urlopen(req, timeout=timeout) as response:
            return response.status, response.read(), time.monotonic() - started
    except urllib.error.HTTPError as error:
        return error.code, error.read(), time.monotonic() - started
    except Exception as error:  # reset, timeout
        return type(error).__name__, b"", time.monotonic() - started


class Server:
    def __init__(self, *flags):
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.process = subprocess.Popen([BINARY, "--listen", f"127.0.0.1:{self.port}", *flags],
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(600):
            try:
                urllib.request.urlopen(self.base + "/readyz", timeout=1)
                break
            except Exception:
                time.sleep(0.1)
        self.cpu = cpu_seconds(self.process.pid)

    def figures(self):
        return cpu_seconds(self.process.pid) - self.cpu, peak_rss_mib(self.process.pid)

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=40)


def healthz_while(server, action):
    """Runs `action` while polling /healthz every 0.1 s; the poll latencies in ms."""
    latencies, done = [], threading.Event()

    def poll():
        while not done.is_set():
            status, _, took = request(server.base + "/healthz", timeout=10)
            latencies.append(took * 1e3 if status == 200 else float("inf"))
            time.sleep(0.1)

    watcher = threading.Thread(target=poll)
    watcher.start()
    try:
        result = action()
    finally:
        done.set()
        watcher.join()
    return result, latencies


def vehicle(i):
    return {"id": f"V{i}", "force_density": {"frequencies_hz": BANDS,
                                             "levels_db": [40 + (i % 7)] * len(BANDS)}}


def case_header_holders():
    """Item 5: 32 connections sending only request heads (chunked or a 32 MiB Content-Length),
    reopened when closed, while 70 genuine 10 KB POST /tvi are sent one after another."""
    server = Server()
    stop = threading.Event()

    def hold(i):
        framing = "Transfer-Encoding: chunked" if i % 2 else "Content-Length: 33554432"
        while not stop.is_set():
            try:
                with socket.create_connection(("127.0.0.1", server.port)) as s:
                    s.sendall(f"POST /tvi HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
                              f"\r\n{framing}\r\n\r\n".encode())
                    s.settimeout(1)
                    while not stop.is_set():
                        try:
                            if not s.recv(1024):
                                break
                        except socket.timeout:
                            continue
            except OSError:
                time.sleep(0.05)

    holders = [threading.Thread(target=hold, args=(i,)) for i in range(32)]
    for t in holders:
        t.start()
    time.sleep(1)
    body = {"vehicles": [vehicle(i) for i in range(60)]}
    statuses = [request(server.base + "/tvi", body)[0] for _ in range(70)]
    stop.set()
    for t in holders:
        t.join()
    cpu, rss = server.figures()
    server.stop()
    ok = statuses.count(200)
    return ("5: 32 head-only uploads held, 70 genuine 10 KB `/tvi`",
            f"{ok} of 70 answered 200 ({len(json.dumps(body)) / 1e3:.0f} KB each)", cpu, rss, "—")


def case_force_density_whole():
    """Item 8: a force density whose second stage (the TM_L at 100 m on a soft soil) does not fit."""
    server = Server()
    body = {"speed_km_h": 100, "site": {"ground": {"s_wave_m_s": 50, "p_wave_m_s": 1000,
                                                   "density_kg_m3": 1800, "damping_ratio": 0.01},
                                        "distance_m": 100}}
    (status, answer, took), health = healthz_while(
        server, lambda: request(server.base + "/force-density/predict", body))
    cpu, rss = server.figures()
    server.stop()
    detail = json.loads(answer).get("errors", [{}])[0].get("detail", "")[:60] if answer else ""
    return ("8: `/force-density/predict`, S 50 / P 1000 m/s, ζ 0.01, 100 m",
            f"{status} after {took:.2f} s (“{detail}…”)", cpu, rss, summary(health))


def case_admitted_behind_work():
    """Item 9: `distances_m: [1, 100]` (about 40 CPU-s) alone, then two heavy requests at once."""
    server = Server()
    heavy = {"distances_m": [1, 100]}
    (first, health) = healthz_while(
        server, lambda: request(server.base + "/transfer-mobility/predict", heavy))
    # Two different uncached sites at once: the second is behind the first's work.
    bodies = [{"distances_m": [1, 60], "ground": {"s_wave_m_s": 200, "damping_ratio": 0.03}},
              {"distances_m": [1, 60], "ground": {"s_wave_m_s": 210, "damping_ratio": 0.03}}]
    results = [None, None]

    def send(i):
        results[i] = request(server.base + "/transfer-mobility/predict", bodies[i])

    threads = [threading.Thread(target=send, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
        time.sleep(0.2)
    for t in threads:
        t.join()
    cpu, rss = server.figures()
    server.stop()
    pair = ", ".join(f"{r[0]} after {r[2]:.1f} s" for r in results)
    return ("9: `/transfer-mobility/predict` `[1, 100]`; then two 60 m sites at once",
            f"{first[0]} after {first[2]:.1f} s; {pair}", cpu, rss, summary(health))


def case_small_time_histories():
    """Item 10: four clients posting a 29 KB /tvi of 200 time histories at distinct rates."""
    server = Server()
    measurements = []
    for i in range(200):
        rate = 2000 + 7 * i
        measurements.append({"velocity_time_history": {"sampling_rate_hz": rate,
                                                       "samples": [1e-4, -2e-4]},
                             "transfer_mobility": {"frequencies_hz": [10], "levels_db": [-60]}})
    body = json.dumps({"vehicles": [{"id": "A", "measurements": measurements[:100]},
                                    {"id": "B", "measurements": measurements[100:]}]}).encode()
    stop = threading.Event()
    statuses = []

    def client():
        while not stop.is_set():
            statuses.append(request(server.base + "/tvi", body)[0])

    def load():
        clients = [threading.Thread(target=client) for _ in range(4)]
        for c in clients:
            c.start()
        time.sleep(8)
        stop.set()
        for c in clients:
            c.join()

    _, health = healthz_while(server, load)
    cpu, rss = server.figures()
    server.stop()
    counts = {s: statuses.count(s) for s in sorted(set(statuses), key=str)}
    return (f"10: 4 clients, {len(body) / 1e3:.0f} KB `/tvi` of 200 time histories, 8 s",
            f"answers {counts}", cpu, rss, summary(health))


def case_one_rule_and_metrics():
    """Item 11: an undeclared query parameter and an unacceptable Accept on GET and POST; then
    whether 401, 403 and 503 answers are counted."""
    server = Server("--api-keys", "k1", "--request-timeout-seconds", "0.001")
    key = {"authorization": "bearer k1"}
    got = [
        request(server.base + "/buildings?colour=red", headers=key)[0],
        request(server.base + "/buildings", headers={**key, "accept": "image/svg+xml"})[0],
        request(server.base + "/tvi?colour=red", {"vehicles": [vehicle(1)]}, headers=key)[0],
        request(server.base + "/tvi", {"vehicles": [vehicle(1)]},
                headers={**key, "accept": "image/png"})[0],
        request(server.base + "/tvi", {"vehicles": [vehicle(1)]})[0],
        request(server.base + "/tvi", {"vehicles": [vehicle(1)]},
                headers={"authorization": "Bearer nope"})[0],
        slow_body_status(server),
    ]
    _, text, _ = request(server.base + "/metrics", headers=key)
    counted = [s for s in ("401", "403", "503") if f'status="{s}"' in text.decode()]
    cpu, rss = server.figures()
    server.stop()
    return ("11: unknown query / Accept on GET and POST; 401, 403, 503 in the metrics",
            f"{got}; counted: {', '.join(counted) or 'none'}", cpu, rss, "—")


def slow_body_status(server):
    """A body that does not arrive within the 1 ms request timeout: the timeout layer's answer."""
    with socket.create_connection(("127.0.0.1", server.port)) as s:
        s.sendall(b"POST /tvi HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer k1\r\n"
                  b"Content-Type: application/json\r\nContent-Length: 100\r\n"
                  b"Connection: close\r\n\r\n{")
        s.settimeout(10)
        answer = s.recv(200).decode(errors="replace")
    return int(answer.split()[1]) if answer.startswith("HTTP/1.1") else answer[:20]


def summary(latencies):
    if not latencies:
        return "—"
    served = [x for x in latencies if x != float("inf")]
    p50 = statistics.median(served) if served else float("nan")
    return f"{len(served)} of {len(latencies)}, p50 {p50:.0f} ms, max {max(latencies):.0f} ms"


def main():
    print("| case | answers | server CPU-s | peak RSS | `/healthz` meanwhile |")
    print("|---|---|---:|---:|---|")
    for case in (case_header_holders, case_force_density_whole, case_admitted_behind_work,
                 case_small_time_histories, case_one_rule_and_metrics):
        name, answers, cpu, rss, health = case()
        print(f"| {name} | {answers} | {cpu:.2f} | {rss:.0f} MiB | {health} |", flush=True)


if __name__ == "__main__":
    main()
