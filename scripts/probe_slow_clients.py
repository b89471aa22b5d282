"""Probes of one-byte clients against the connection cap, and HTTP/2 streams that never get
flow-control window. Bounded in time (about two minutes in all).

Starts the release binary (`TVI_BINARY`, default `target/release/tvi-service`) on a free
loopback port for each case and prints one table row per case: genuine `GET /healthz` answers
(HTTP/1.1, one connection each) during the attack, the server's peak RSS (VmHWM), its CPU
seconds, and for the HTTP/2 cases how many attack connections were still open at the end and how
SIGTERM went. Run: `cargo build --release && python3 scripts/probe_slow_clients.py`.

Case 7: 40 clients that each send `G` and reconnect as soon as they are closed, against
`--max-connections 40`, for 10 s; /healthz is tried every 50 ms.
Case 6: 25 connections with HTTP/2 prior knowledge, SETTINGS_INITIAL_WINDOW_SIZE = 0, then 200
HEADERS frames each for GET /openapi.json; after 12 s, SIGTERM while one more such connection
holds streams waiting for window. On a build with `--http2` it runs twice: without the flag
(HTTP/2 refused) and with it.
"""
import socket
import struct
import subprocess
import threading
import time

from probe_common import BINARY, cpu_seconds, free_port, peak_rss_mib

PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n"


def start(args):
    port = free_port()
    server = subprocess.Popen([BINARY, "--listen", f"127.0.0.1:{port}",
                               "--warm-vehicle-model", "false", *args],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # Ready: the profiles are computed, so that the CPU seconds below are the attack's.
    for _ in range(400):
        if healthz(port, "/readyz") == "200":
            break
        time.sleep(0.05)
    return server, port


def healthz(port, path="/healthz", timeout=2.0):
    """One GET on a new connection: its status, or what happened instead."""
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
            s.sendall(f"GET {path} HTTP/1.1\r\nHost: probe\r\nConnection: close\r\n\r\n".encode())
            answer = b""
            while not answer.endswith(b"\r\n") or b" " not in answer:
                chunk = s.recv(64)
                if not chunk:
                    break
                answer += chunk
            return answer.split(b" ")[1].decode() if answer.startswith(b"HTTP/1.1 ") else "closed"
    except ConnectionResetError:
        return "reset"
    except (socket.timeout, TimeoutError):
        return "timeout"
    except OSError:
        return "refused"


def genuine_requests(port, seconds, stop):
    outcomes = {}
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not stop.is_set():
        outcome = healthz(port)
        outcomes[outcome] = outcomes.get(outcome, 0) + 1
        time.sleep(0.05)
    return outcomes


def describe(outcomes):
    tries = sum(outcomes.values())
    others = ", ".join(f"{n} {k}" for k, n in sorted(outcomes.items()) if k != "200")
    return f"{outcomes.get('200', 0)} of {tries} ({others or 'all 200'})"


def one_byte_client(port, stop, connections):
    while not stop.is_set():
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
                connections[0] += 1
                s.sendall(b"G")
                while not stop.is_set():
                    try:
                        if not s.recv(4096):
                            break
                    except socket.timeout:
                        continue
        except OSError:
            time.sleep(0.001)


def case_one_byte_clients():
    server, port = start(["--max-connections", "40"])
    stop, connections = threading.Event(), [0]
    attackers = [threading.Thread(target=one_byte_client, args=(port, stop, connections))
                 for _ in range(40)]
    cpu = cpu_seconds(server.pid)
    for attacker in attackers:
        attacker.start()
    time.sleep(1)
    outcomes = genuine_requests(port, 10, threading.Event())
    stop.set()
    for attacker in attackers:
        attacker.join()
    row = ("7: 40 one-byte reconnecting clients, --max-connections 40", describe(outcomes),
           peak_rss_mib(server.pid), cpu_seconds(server.pid) - cpu,
           f"{connections[0]} attack connections", "")
    server.kill()
    server.wait()
    return row


def frame(kind, flags, stream_id, payload=b""):
    return struct.pack(">I", len(payload))[1:] + bytes([kind, flags]) + struct.pack(">I", stream_id) + payload


def openapi_headers(port):
    authority = f"127.0.0.1:{port}".encode()
    path = b"/openapi.json"
    # :method GET and :scheme http from the static table, :path and :authority as literals
    # without indexing (name from the static table), no Huffman coding.
    return (b"\x82\x86\x04" + bytes([len(path)]) + path + b"\x01" + bytes([len(authority)])
            + authority)


class StalledH2:
    """A prior-knowledge HTTP/2 connection that never opens any stream's window."""

    def __init__(self, port, streams):
        self.frames = {}
        self.closed = False
        self.socket = socket.create_connection(("127.0.0.1", port), timeout=5)
        block = openapi_headers(port)
        data = PREFACE + frame(0x4, 0, 0, struct.pack(">HI", 0x4, 0))
        for i in range(streams):
            data += frame(0x1, 0x5, 1 + 2 * i, block)
        try:
            self.socket.sendall(data)
        except OSError:
            self.closed = True
        self.reader = threading.Thread(target=self.read, daemon=True)
        self.reader.start()

    def read(self):
        buffer = b""
        self.socket.settimeout(None)
        while True:
            try:
                chunk = self.socket.recv(65536)
            except OSError:
                chunk = b""
            if not chunk:
                self.closed = True
                return
            buffer += chunk
            while len(buffer) >= 9:
                length = int.from_bytes(buffer[:3], "big")
                if len(buffer) < 9 + length:
                    break
                kind = buffer[3]
                if kind == 0x4 and not buffer[4] & 0x1:
                    try:  # acknowledge the server's SETTINGS, as a client must
                        self.socket.sendall(frame(0x4, 0x1, 0))
                    except OSError:
                        pass
                if kind == 0x3:  # RST_STREAM: 0x7 REFUSED_STREAM, 0x8 CANCEL
                    kind = (0x3, int.from_bytes(buffer[9:13], "big"))
                self.frames[kind] = self.frames.get(kind, 0) + 1
                buffer = buffer[9 + length:]


def case_http2(label, args):
    server, port = start(args)
    cpu = cpu_seconds(server.pid)
    stop = threading.Event()
    outcomes = {}
    watcher = threading.Thread(target=lambda: outcomes.update(genuine_requests(port, 12, stop)))
    watcher.start()
    attack = [StalledH2(port, 200) for _ in range(25)]
    time.sleep(12)
    stop.set()
    watcher.join()
    still_open = sum(not c.closed for c in attack)
    answered = sum(c.frames.get(0x1, 0) for c in attack)
    refused = sum(c.frames.get((0x3, 0x7), 0) for c in attack)
    cancelled = sum(c.frames.get((0x3, 0x8), 0) for c in attack)
    rss = peak_rss_mib(server.pid)
    # One more stalled connection, then SIGTERM: how long until the process exits.
    last = StalledH2(port, 16)
    time.sleep(1)
    cpu = cpu_seconds(server.pid) - cpu
    signalled = time.monotonic()
    server.terminate()
    try:
        code = server.wait(timeout=40)
        exit_text = f"exit {code} after {time.monotonic() - signalled:.1f} s"
    except subprocess.TimeoutExpired:
        server.kill()
        server.wait()
        exit_text = "still running 40 s after SIGTERM"
    for c in attack + [last]:
        c.socket.close()
    return (label, describe(outcomes), rss, cpu,
            f"{still_open} of 25 open after 12 s; {answered} answer heads, {refused} streams "
            f"refused, {cancelled} reset for want of window",
            exit_text)


def main():
    rows = [case_one_byte_clients()]
    has_flag = "--http2" in subprocess.run([BINARY, "--help"], capture_output=True, text=True).stdout
    rows.append(case_http2("6: 25 h2 connections x 200 streams, window 0" +
                           (" (default: no --http2)" if has_flag else ""), []))
    if has_flag:
        rows.append(case_http2("6: the same with --http2", ["--http2"]))
    print(f"binary: {BINARY}")
    print("| case | genuine /healthz 200 | peak RSS MiB | server CPU-s | attack | SIGTERM |")
    print("|---|---|---:|---:|---|---|")
    for case, served, rss, cpu, attack, exit_text in rows:
        print(f"| {case} | {served} | {rss:.0f} | {cpu:.2f} | {attack} | {exit_text} |")


if __name__ == "__main__":
    main()
