#!/usr/bin/env bash
# What clients without a token can make furrowd hold, on loopback.
#
#   tests/bench/preauth_bench.sh [BUILD_DIR] [CONNECTIONS=600]
#
# Starts furrowd (temporary data dir, default limits but --max-connections-per-address 1024, so
# that every connection is served and only the header-phase check stands between them and the
# body buffers), then opens CONNECTIONS connections at once that each POST /v1/fields with a
# body of max-body-bytes - 1 (4 MiB - 1) and no token. Prints furrowd's resident memory before
# and its peak (VmHWM) after, how the connections were answered, and the seconds it took.
# Nothing leaves 127.0.0.1.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" curl python3
connections="${2:-600}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log" --max-connections-per-address 1024 \
  --log-level warn
port="${api##*:}"

before="$(bench_rss_kib "$furrowd_pid")"
python3 - "$port" "$connections" <<'PY'
import collections, socket, sys, threading, time

port, count = int(sys.argv[1]), int(sys.argv[2])
size = 4 * 1024 * 1024 - 1
header = ("POST /v1/fields HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
          "Content-Length: %d\r\n\r\n" % size).encode()
chunk = b"x" * 65536
answers = collections.Counter()
lock = threading.Lock()
start = threading.Barrier(count + 1)

def client():
    status = "no answer"
    try:
        s = socket.create_connection(("127.0.0.1", port), timeout=60)
        start.wait()
        s.sendall(header)
        try:
            for _ in range(size // len(chunk) + 1):
                s.sendall(chunk)
        except OSError:
            pass  # furrowd closed the connection after its answer
        line = s.recv(64).split(b"\r\n")[0].decode(errors="replace")
        status = line[9:12] if line.startswith("HTTP/1.1 ") else "no answer"
    except (OSError, threading.BrokenBarrierError):
        pass
    with lock:
        answers[status] += 1

threads = [threading.Thread(target=client) for _ in range(count)]
for t in threads:
    t.start()
start.wait()
began = time.monotonic()
for t in threads:
    t.join()
print("connections %d, answers %s, %.1f s" % (
    count, ", ".join("%s x%d" % kv for kv in sorted(answers.items())), time.monotonic() - began))
PY
echo "furrowd resident memory: before ${before} KiB, peak $(bench_rss_kib "$furrowd_pid" VmHWM) KiB"
