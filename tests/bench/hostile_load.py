#!/usr/bin/env python3
"""Hostile HTTP clients against a furrowd on 127.0.0.1, for tests/bench/hostile_bench.sh.

  hostile_load.py --port P --token T --mission ID [--duration-s S] [--idle N] [--slowloris N]

Runs, each on its own thread, until --duration-s passes or SIGTERM:
  idle       N connections that never send a byte (re-opened when furrowd closes them);
  slowloris  N connections sending a request header a byte per 0.1 s, never finishing it;
  oversized  one connection after another sending a 64 KiB header (furrowd answers 431);
  garbage    two valid requests then garbage, pipelined (200, 200, then 400 and the close);
  never-read every 0.5 s a connection that pipelines 200 mission reads and never reads a byte
             (furrowd closes it at its write timeout; kept by this side for 10 s).
Prints one JSON line of counts at the end; "unexpected" counts answers that differ from the
documented ones. Nothing leaves 127.0.0.1.
"""
import argparse
import json
import select
import signal
import socket
import threading
import time

HOST = "127.0.0.1"


def connect(port):
    sock = socket.create_connection((HOST, port), timeout=10)
    sock.settimeout(10)
    return sock


def closed_by_peer(sock):
    """True when the peer closed or reset the connection (bytes received are discarded)."""
    try:
        while select.select([sock], [], [], 0)[0]:
            if not sock.recv(65536):
                return True
        return False
    except OSError:
        return True


def read_statuses(sock, count):
    """Reads up to `count` responses' status codes (bodies framed by Content-Length)."""
    data, statuses = b"", []
    while len(statuses) < count:
        end = data.find(b"\r\n\r\n")
        if end < 0:
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
            continue
        head = data[:end].decode("latin-1").split("\r\n")
        statuses.append(int(head[0].split()[1]))
        length = 0
        for line in head[1:]:
            name, _, value = line.partition(":")
            if name.lower() == "content-length":
                length = int(value)
        while len(data) < end + 4 + length:
            chunk = sock.recv(65536)
            if not chunk:
                return statuses
            data += chunk
        data = data[end + 4 + length:]
    return statuses


class Load:
    def __init__(self, args):
        self.args = args
        self.stop = threading.Event()
        self.lock = threading.Lock()
        self.counts = {"idle_closed": 0, "slowloris_cut": 0, "oversized_431": 0,
                       "garbage_400": 0, "never_readers": 0, "unexpected": 0, "errors": 0}

    def add(self, key, n=1):
        with self.lock:
            self.counts[key] += n

    def guarded(self, body):
        def run():
            while not self.stop.is_set():
                try:
                    body()
                except OSError:
                    self.add("errors")
                    time.sleep(0.1)
        return run

    def idle(self):
        socks = [connect(self.args.port) for _ in range(self.args.idle)]
        while not self.stop.wait(0.2):
            for i, sock in enumerate(socks):
                if closed_by_peer(sock):
                    self.add("idle_closed")
                    sock.close()
                    socks[i] = connect(self.args.port)
        for sock in socks:
            sock.close()

    def slowloris(self):
        start = b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: "
        socks = []
        for _ in range(self.args.slowloris):
            sock = connect(self.args.port)
            sock.sendall(start)
            socks.append(sock)
        while not self.stop.wait(0.1):
            for i, sock in enumerate(socks):
                cut = closed_by_peer(sock)
                if not cut:
                    try:
                        sock.send(b"a")
                    except OSError:
                        cut = True
                if cut:
                    self.add("slowloris_cut")
                    sock.close()
                    socks[i] = connect(self.args.port)
                    socks[i].sendall(start)
        for sock in socks:
            sock.close()

    def oversized(self):
        request = (b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + b"a" * 65536 +
                   b"\r\n\r\n")
        with connect(self.args.port) as sock:
            try:
                sock.sendall(request)
            except OSError:
                pass  # furrowd stops reading at its header limit
            self.add("oversized_431" if read_statuses(sock, 1) == [431] else "unexpected")
        time.sleep(0.05)

    def garbage(self):
        health = b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"
        with connect(self.args.port) as sock:
            sock.sendall(health + health + b"\x01\x02 garbage\r\n\r\n" + health)
            statuses = read_statuses(sock, 4)
            self.add("garbage_400" if statuses == [200, 200, 400] else "unexpected")
        time.sleep(0.05)

    def never_read(self):
        request = ("GET /v1/missions/%d HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                   "Authorization: Bearer %s\r\n\r\n" % (self.args.mission, self.args.token))
        held = []
        while not self.stop.wait(0.5):
            sock = connect(self.args.port)
            sock.sendall(request.encode() * 200)
            held.append((time.monotonic(), sock))
            self.add("never_readers")
            while held and time.monotonic() - held[0][0] > 10:
                held.pop(0)[1].close()
        for _, sock in held:
            sock.close()

    def run(self):
        kinds = [self.idle, self.slowloris, self.oversized, self.garbage, self.never_read]
        threads = [threading.Thread(target=self.guarded(kind), daemon=True) for kind in kinds]
        for thread in threads:
            thread.start()
        self.stop.wait(self.args.duration_s)
        self.stop.set()
        for thread in threads:
            thread.join(15)
        print(json.dumps(self.counts), flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--token", required=True)
    parser.add_argument("--mission", type=int, required=True)
    parser.add_argument("--duration-s", type=float, default=3600)
    parser.add_argument("--idle", type=int, default=500)
    parser.add_argument("--slowloris", type=int, default=50)
    args = parser.parse_args()
    load = Load(args)
    signal.signal(signal.SIGTERM, lambda *_: load.stop.set())
    load.run()


if __name__ == "__main__":
    main()
