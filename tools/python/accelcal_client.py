#!/usr/bin/python3
"""A minimal accelcald client using only the standard library (docs/protocol.md).

    tools/python/accelcal_client.py --socket /run/accelcald/accelcald.sock --count 10
    tools/python/accelcal_client.py --status
    tools/python/accelcal_client.py --shm --count 10

Connects to the Unix socket, reads the VERSION greeting, then either asks for ?STATUS; or
watches and prints SAMPLE objects (corrected acceleration in m/s^2); with --shm it reads the
samples from the daemon's shared-memory ring instead (layout in docs/protocol.md), polling it.
When nothing arrives for --timeout seconds (default 5: the sensor stopped, or the daemon is
stuck) it says so and exits with status 1.
"""
import argparse
import json
import math
import mmap
import os
import socket
import struct
import sys
import time

RING_HEADER = struct.Struct("<4s5I")  # magic, version, header_size, slot_size, record_size, capacity
# Records (docs/protocol.md): ACS1 = magic, flags, seq, t_mono_ns, acc, raw, temp_c, reserved;
# ACS2 (protocol 1.6, ring version 2) appends the gyro's corrected and raw rates (rad/s).
RECORDS = {1: struct.Struct("<4sIQq3f3ffI"), 2: struct.Struct("<4sIQq3f3ffI3f3f")}
MAGICS = {1: b"ACS1", 2: b"ACS2"}
FLAG_CALIBRATED = 1
FLAG_GYRO = 4


class NoData(Exception):
    """Nothing arrived within the timeout."""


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
        try:
            line = self.reader.readline()
        except TimeoutError:
            raise NoData("accelcald sent nothing in time") from None
        if not line:
            raise ConnectionError("accelcald closed the connection")
        return json.loads(line)

    def wait_for(self, cls):
        """The next object of class `cls`; NoData if none comes within the timeout (other
        objects, e.g. STATUS while the sensor is lost, do not count as an answer)."""
        timeout = self.sock.gettimeout()
        deadline = time.monotonic() + timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise NoData(f"no {cls} from accelcald for {timeout:g} s")
            self.sock.settimeout(remaining)
            try:
                obj = self.next_object()
            except NoData:
                raise NoData(f"no {cls} from accelcald for {timeout:g} s") from None
            finally:
                self.sock.settimeout(timeout)
            if obj.get("class") == "ERROR":
                raise RuntimeError(obj["message"])
            if obj.get("class") == cls:
                return obj


def print_sample(seq, t_mono, acc, calibrated, gyro=None):
    ax, ay, az = acc
    flag = "" if calibrated else "  (uncalibrated)"
    rates = ""
    if gyro is not None:
        rates = "  gyro {:+8.5f} {:+8.5f} {:+8.5f} rad/s".format(*gyro)
    print(f"{seq:>8} {t_mono:.6f}  {ax:+9.5f} {ay:+9.5f} {az:+9.5f} m/s^2"
          f"  |a| {math.sqrt(ax * ax + ay * ay + az * az):.5f}{rates}{flag}", flush=True)


def ring_version_for(client):
    """Ring version 2 (records with the gyro) from a protocol 1.6 daemon on; an older one
    refuses a number in ?WATCH's shm."""
    major, minor = client.version.get("proto_major", 1), client.version.get("proto_minor", 0)
    return 2 if (major, minor) >= (1, 6) else 1


def open_ring(client):
    """?WATCH with shm: the SAMPLE_RING line brings the ring's memfd (SCM_RIGHTS)."""
    wanted = ring_version_for(client)
    client.send('?WATCH={"enable":true,"shm":%s};' % ("2" if wanted == 2 else "true"))
    received, ring_fd = b"", None
    while b'"SAMPLE_RING"' not in received:
        data, fds, _, _ = socket.recv_fds(client.sock, 65536, 1)
        if not data:
            raise ConnectionError("accelcald closed the connection")
        received += data
        if fds:
            ring_fd = fds[0]
    if ring_fd is None:
        raise RuntimeError("SAMPLE_RING came without its file descriptor")
    ring = mmap.mmap(ring_fd, 0, mmap.MAP_SHARED, mmap.PROT_READ)
    os.close(ring_fd)
    magic, version, header_size, slot_size, record_size, capacity = RING_HEADER.unpack_from(ring)
    if magic != b"ACR1" or version not in RECORDS or record_size != RECORDS[version].size:
        raise RuntimeError(f"not a sample ring this client reads: {magic!r} version {version}, "
                           f"{record_size}-byte records")
    return ring, version, header_size, slot_size, capacity


def watch_ring(client, count, timeout):
    # Python has no memory fences: the seqlock check below is enough on x86; on ARM use the
    # C++ reader (lib/protocol/sample_ring.hpp).
    ring, version, header_size, slot_size, capacity = open_ring(client)
    record_format = RECORDS[version]

    def published():
        return struct.unpack_from("<Q", ring, 24)[0]

    n = published()  # start with the next record written
    printed = 0
    last_new = time.monotonic()
    while printed < count:
        if published() <= n:
            if time.monotonic() - last_new > timeout:
                raise NoData(f"no new sample in the shared-memory ring for {timeout:g} s")
            time.sleep(0.0005)
            continue
        last_new = time.monotonic()
        n = max(n, published() - capacity)  # lapped: skip to the oldest still there
        offset = header_size + (n % capacity) * slot_size
        before = struct.unpack_from("<Q", ring, offset)[0]
        record = record_format.unpack_from(ring, offset + 8)
        after = struct.unpack_from("<Q", ring, offset)[0]
        n += 1
        if not before == after == 2 * n:  # overwritten while read: skip it
            continue
        magic, flags, seq, t_mono_ns, ax, ay, az = record[:7]
        if magic != MAGICS[version]:
            raise RuntimeError(f"sample ring record with the magic {magic!r}")
        gyro = record[12:15] if flags & FLAG_GYRO else None
        print_sample(seq, t_mono_ns / 1e9, (ax, ay, az), flags & FLAG_CALIBRATED, gyro)
        printed += 1
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--socket", default="/run/accelcald/accelcald.sock")
    parser.add_argument("--count", type=int, default=10, help="samples to print")
    parser.add_argument("--status", action="store_true", help="print STATUS and exit")
    parser.add_argument("--shm", action="store_true",
                        help="read samples from the shared-memory ring")
    parser.add_argument("--timeout", type=float, default=5.0,
                        help="seconds to wait for each answer or sample (default 5)")
    args = parser.parse_args()
    try:
        return run(args)
    except NoData as e:
        print(f"accelcal_client: {args.socket}: {e}", file=sys.stderr)
        return 1
    except (ConnectionError, RuntimeError) as e:
        print(f"accelcal_client: {args.socket}: {e}", file=sys.stderr)
        return 1


def run(args):
    try:
        client = Client(args.socket, args.timeout)
    except NoData:
        raise NoData(f"no VERSION greeting within {args.timeout:g} s") from None
    except OSError as e:
        print(f"accelcal_client: cannot connect to {args.socket}: {e.strerror or e}",
              file=sys.stderr)
        return 1
    if args.status:
        client.send("?STATUS;")
        print(json.dumps(client.wait_for("STATUS"), indent=2))
        return 0
    if args.shm:
        return watch_ring(client, args.count, args.timeout)
    client.send('?WATCH={"enable":true,"raw":false};')
    for _ in range(args.count):
        s = client.wait_for("SAMPLE")
        print_sample(s["seq"], s["t_mono"], s["acc"], s["calibrated"], s.get("gyro"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
