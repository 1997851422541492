#!/usr/bin/env python3
"""A minimal accelcald client using only the standard library (docs/protocol.md).

    tools/python/accelcal_client.py --socket /run/accelcald/accelcald.sock --count 10
    tools/python/accelcal_client.py --status

Connects to the Unix socket, reads the VERSION greeting, then either asks for ?STATUS; or
watches and prints SAMPLE objects (corrected acceleration in m/s^2).
"""
import argparse
import json
import math
import socket
import sys


class Client:
    def __init__(self, path, timeout=5.0):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout)
        self.sock.connect(path)
        self.reader = self.sock.makefile("r", encoding="utf-8", newline="\n")
        version = self.next_object()
        if version.get("class") != "VERSION":
            raise RuntimeError(f"{path}: expected VERSION, got {version.get('class')}")
        self.version = version

    def send(self, command):
        self.sock.sendall((command + "\n").encode())

    def next_object(self):
        line = self.reader.readline()
        if not line:
            raise ConnectionError("accelcald closed the connection")
        return json.loads(line)

    def wait_for(self, cls):
        while True:
            obj = self.next_object()
            if obj.get("class") == "ERROR":
                raise RuntimeError(obj["message"])
            if obj.get("class") == cls:
                return obj


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--socket", default="/run/accelcald/accelcald.sock")
    parser.add_argument("--count", type=int, default=10, help="samples to print")
    parser.add_argument("--status", action="store_true", help="print STATUS and exit")
    args = parser.parse_args()
    try:
        client = Client(args.socket)
    except OSError as e:
        print(f"accelcal_client: cannot connect to {args.socket}: {e.strerror or e}",
              file=sys.stderr)
        return 1
    if args.status:
        client.send("?STATUS;")
        print(json.dumps(client.wait_for("STATUS"), indent=2))
        return 0
    client.send('?WATCH={"enable":true,"raw":false};')
    for _ in range(args.count):
        s = client.wait_for("SAMPLE")
        ax, ay, az = s["acc"]
        flag = "" if s["calibrated"] else "  (uncalibrated)"
        print(f"{s['seq']:>8} {s['t_mono']:.6f}  {ax:+9.5f} {ay:+9.5f} {az:+9.5f} m/s^2"
              f"  |a| {math.sqrt(ax * ax + ay * ay + az * az):.5f}{flag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
