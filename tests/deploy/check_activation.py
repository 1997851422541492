#!/usr/bin/env python3
"""accelcald started as systemd starts it, without systemd: the listening socket passed as
fd 3 (LISTEN_FDS, via systemd-socket-activate, as accelcald.socket does), NOTIFY_SOCKET and
WATCHDOG_USEC set as for Type=notify with WatchdogSec=. Checks that the real daemon serves on
the passed socket, says READY=1 with a STATUS=, pings the watchdog at about half the timeout,
and says STOPPING=1 on SIGTERM.

Usage: check_activation.py ACCELCALD CONFIG
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

WATCHDOG_USEC = 1_000_000  # pings expected every ~0.5 s


def fail(message, messages=()):
    print("FAIL:", message)
    for m in messages:
        print("  notify:", m.replace("\n", " | "))
    sys.exit(1)


def receive_all(sock, until, stop):
    """Notify datagrams until `stop(messages)` holds or the deadline passes."""
    messages = []
    while time.monotonic() < until and not stop(messages):
        sock.settimeout(max(0.01, until - time.monotonic()))
        try:
            messages.append(sock.recv(4096).decode())
        except socket.timeout:
            break
    return messages


def main():
    daemon, config = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="accelcal-activation-") as tmp:
        notify_path = os.path.join(tmp, "notify")
        socket_path = os.path.join(tmp, "accelcald.sock")
        notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        notify.bind(notify_path)

        # The daemon's own default path is elsewhere: serving on socket_path proves it took
        # the passed socket instead of making its own.
        command = ["systemd-socket-activate", "-l", socket_path,
                   "-E", "NOTIFY_SOCKET=" + notify_path,
                   "-E", "WATCHDOG_USEC=%d" % WATCHDOG_USEC,
                   daemon, "--config", config, "--sensor", "sim",
                   "--state-directory", os.path.join(tmp, "state"),
                   "--socket", os.path.join(tmp, "unused.sock")]
        os.mkdir(os.path.join(tmp, "state"))
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        try:
            for _ in range(100):  # systemd-socket-activate binds, then waits for a client
                if os.path.exists(socket_path):
                    break
                time.sleep(0.05)
            client = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            client.connect(socket_path)
            client.settimeout(10)
            first = client.makefile().readline()
            try:
                version = json.loads(first)
            except ValueError:
                fail("no JSON greeting on the passed socket: %r" % first)
            if version.get("class") != "VERSION":
                fail("first object is not VERSION: %r" % first)
            print("served on the passed socket:", first.strip())
            if os.path.exists(os.path.join(tmp, "unused.sock")):
                fail("the daemon made its own socket although one was passed")

            messages = receive_all(notify, time.monotonic() + 10,
                                   lambda ms: sum(m == "WATCHDOG=1" for m in ms) >= 3)
            ready = [m for m in messages if m.startswith("READY=1")]
            if not ready:
                fail("no READY=1", messages)
            if "\nSTATUS=" not in ready[0] or len(ready[0].split("\nSTATUS=")[1]) == 0:
                fail("READY=1 without a STATUS=", messages)
            print("ready:", ready[0].replace("\n", " | "))
            pings = sum(m == "WATCHDOG=1" for m in messages)
            if pings < 3:
                fail("fewer than 3 watchdog pings within 10 s (timeout %d us)" % WATCHDOG_USEC,
                     messages)
            print("watchdog pings:", pings)

            proc.send_signal(signal.SIGTERM)
            messages = receive_all(notify, time.monotonic() + 10,
                                   lambda ms: "STOPPING=1" in ms)
            if "STOPPING=1" not in messages:
                fail("no STOPPING=1 after SIGTERM", messages)
            status = proc.wait(timeout=10)
            if status != 0:
                fail("exit status %d after SIGTERM" % status)
            print("STOPPING=1, exit status 0")
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            output = proc.stdout.read().decode(errors="replace")
            if output:
                print("--- daemon output ---")
                print(output[-3000:])


if __name__ == "__main__":
    main()
