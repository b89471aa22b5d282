"""Prints a TCP port on 127.0.0.1 that is free now: the scripts that start a service for a check
take one each, so that two runs on one machine (or a service a developer left running) never
answer each other's requests (two concurrent CI runs once shared the fixed port 18180)."""

import socket

with socket.socket() as probe:
    probe.bind(("127.0.0.1", 0))
    print(probe.getsockname()[1])
