"""What the probe scripts (`scripts/probe_*.py`) share: a free loopback port, the server's CPU
seconds and its peak RSS from /proc, and the binary they start."""
import os
import socket

ROOT = os.path.join(os.path.dirname(__file__), "..")
BINARY = os.environ.get("TVI_BINARY", os.path.join(ROOT, "target", "release", "tvi-service"))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def cpu_seconds(pid):
    """User and system CPU seconds of process `pid` so far."""
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def peak_rss_mib(pid):
    """The peak resident set of process `pid` so far (VmHWM), MiB."""
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")
