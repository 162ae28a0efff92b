#!/usr/bin/env bash
# What requests with made-up methods cost furrowd: RSS, /metrics and the log, before and after.
#
#   tests/bench/metrics_growth_bench.sh [BUILD_DIR] [REQUESTS=10000] [METHOD_BYTES=15000]
#
# Starts furrowd (temporary data dir, default limits), then sends REQUESTS requests without a
# token, each with its own method of METHOD_BYTES bytes ("X<n>QQQ..."), on kept-alive loopback
# connections. Prints furrowd's resident memory (VmRSS), the size of GET /metrics and the time to
# fetch it, and the log's size, before and after; and the longest log line. Everything stops by
# itself; nothing leaves 127.0.0.1.
set -euo pipefail

# shellcheck source=tests/bench/bench_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"
bench_setup "${1:-$root/build}" curl python3
requests="${2:-10000}"
method_bytes="${3:-15000}"

bench_start_furrowd "$furrowd" "$work/data" "$work/furrowd.log"
port="${api##*:}"

rss_mb() {
  awk -v kib="$(bench_rss_kib "$furrowd_pid")" 'BEGIN {printf "%.1f", kib / 1024}'
}

# "BYTES SECONDS" of one GET /metrics.
scrape() {
  curl -fsS "${auth[@]}" -o "$work/metrics.txt" -w '%{size_download} %{time_total}\n' \
    "$api/metrics"
}

log_kb() {
  du -k "$work/furrowd.log" | cut -f1
}

before_rss="$(rss_mb)"
read -r before_bytes before_s <<<"$(scrape)"
before_series="$(grep -c '^furrow_' "$work/metrics.txt")"
before_log="$(log_kb)"

python3 - "$port" "$requests" "$method_bytes" <<'EOF'
import socket, sys

port, requests, method_bytes = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])


def connect():
    return socket.create_connection(("127.0.0.1", port))


def read_response(sock, buffer):
    """Reads one response (Content-Length framed); returns (keep_alive, rest of the buffer)."""
    while b"\r\n\r\n" not in buffer:
        chunk = sock.recv(65536)
        if not chunk:
            return False, b""
        buffer += chunk
    head, _, buffer = buffer.partition(b"\r\n\r\n")
    length, close = 0, False
    for line in head.split(b"\r\n")[1:]:
        name, _, value = line.partition(b":")
        if name.strip().lower() == b"content-length":
            length = int(value)
        if name.strip().lower() == b"connection" and b"close" in value.lower():
            close = True
    while len(buffer) < length:
        chunk = sock.recv(65536)
        if not chunk:
            return False, b""
        buffer += chunk
    return not close, buffer[length:]


sock, buffer = connect(), b""
for n in range(requests):
    method = ("X%d" % n).encode().ljust(method_bytes, b"Q")
    sock.sendall(method + b" /v1/fields HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
    keep_alive, buffer = read_response(sock, buffer)
    if not keep_alive:
        sock.close()
        sock, buffer = connect(), b""
EOF

sleep 1  # the last requests' metrics and log lines
after_rss="$(rss_mb)"
read -r after_bytes after_s <<<"$(scrape)"
after_series="$(grep -c '^furrow_' "$work/metrics.txt")"
after_log="$(log_kb)"
longest_line="$(awk '{ if (length($0) > max) max = length($0) } END { print max }' "$work/furrowd.log")"

echo "furrowd, $requests requests with made-up methods of $method_bytes bytes (no token)"
printf '%-8s %10s %16s %16s %14s %10s\n' "" "RSS MB" "/metrics bytes" "/metrics series" "/metrics s" "log KB"
printf '%-8s %10s %16s %16s %14s %10s\n' before "$before_rss" "$before_bytes" "$before_series" \
  "$before_s" "$before_log"
printf '%-8s %10s %16s %16s %14s %10s\n' after "$after_rss" "$after_bytes" "$after_series" \
  "$after_s" "$after_log"
echo "longest log line: $longest_line bytes"
