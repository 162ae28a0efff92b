#!/usr/bin/env python3
"""The fleet side of tests/bench/soak.sh: keeps every robot busy, then checks the telemetry.

  soak_fleet.py dispatch --api URL --token T --field-id F --robots r1,r2,... --duration-s S
                         --out MISSIONS.json
      Every 0.5 s: each robot that is online (idle) gets a new mission planned on field F
      (POST /v1/missions with an Idempotency-Key) and dispatched to it. After S seconds no more
      are dispatched; it waits (at most 180 s) until every dispatched mission has ended, then
      writes {mission id: {"robot": id, "status": status}} to MISSIONS.json.
      Prints the first dispatched mission ids on stdout as soon as every robot has one (soak.sh
      gives them to wrk), one line: "first-missions ID...".
  soak_fleet.py check --api URL --token T --missions MISSIONS.json AGENT_LOG...
      For every mission an agent logged as ended ("mission M: completed, N telemetry samples"),
      the stored telemetry must be seq 0..N-1, each once: the report's sample_count == N,
      seq.min == 0, seq.max == N - 1, contiguous, nothing missing. Prints a summary; exit 1 if
      a mission lost telemetry, if no mission completed, or if a dispatched mission did not
      complete.
Nothing leaves 127.0.0.1.
"""
import argparse
import json
import re
import sys
import time
import urllib.error
import urllib.request


class Api:
    def __init__(self, base, token):
        self.base, self.token = base, token

    def call(self, method, path, body=None, headers=None):
        request = urllib.request.Request(self.base + path, method=method,
                                         data=None if body is None else json.dumps(body).encode())
        request.add_header("Authorization", "Bearer " + self.token)
        if body is not None:
            request.add_header("Content-Type", "application/json")
        for name, value in (headers or {}).items():
            request.add_header(name, value)
        try:
            with urllib.request.urlopen(request, timeout=30) as response:
                return response.status, json.loads(response.read() or b"null")
        except urllib.error.HTTPError as error:
            return error.code, json.loads(error.read() or b"null")


def dispatch(args):
    api = Api(args.api, args.token)
    robots = args.robots.split(",")
    missions, busy_since, planned = {}, {}, 0
    first, announced = {}, False
    deadline = time.monotonic() + args.duration_s
    while time.monotonic() < deadline:
        status, listed = api.call("GET", "/v1/robots")
        online = {r["id"] for r in listed["robots"] if r["status"] == "online"} \
            if status == 200 else set()
        for robot in robots:
            # A robot just dispatched may still show online until it echoes the order.
            if robot not in online or time.monotonic() - busy_since.get(robot, -1e9) < 2:
                continue
            planned += 1
            status, mission = api.call(
                "POST", "/v1/missions",
                {"field_id": args.field_id, "order": "paper", "swath_width_m": 1.0},
                {"Idempotency-Key": "soak-dispatch-%d" % planned})
            if status != 201:
                print("soak_fleet: POST /v1/missions -> %d %s" % (status, mission), file=sys.stderr)
                continue
            status, body = api.call("POST", "/v1/missions/%d/dispatch" % mission["id"],
                                    {"robot_id": robot})
            if status != 202:
                print("soak_fleet: dispatch of %d to %s -> %d %s" % (mission["id"], robot, status,
                                                                   body), file=sys.stderr)
                continue
            missions[mission["id"]] = {"robot": robot}
            busy_since[robot] = time.monotonic()
            first.setdefault(robot, mission["id"])
        if not announced and len(first) == len(robots):
            print("first-missions " + " ".join(str(m) for m in sorted(first.values())), flush=True)
            announced = True
        time.sleep(0.5)
    if not announced:
        print("first-missions " + " ".join(str(m) for m in sorted(first.values())), flush=True)

    end_by = time.monotonic() + 180
    terminal = {"completed", "aborted", "cancelled"}
    while True:
        for mission_id, entry in missions.items():
            if entry.get("status") not in terminal:
                status, body = api.call("GET", "/v1/missions/%d" % mission_id)
                entry["status"] = body["status"] if status == 200 else "http %d" % status
        if all(e["status"] in terminal for e in missions.values()) or time.monotonic() > end_by:
            break
        time.sleep(1)
    time.sleep(2)  # the last telemetry batch is stored a moment after the completion
    with open(args.out, "w") as out:
        json.dump(missions, out)


ENDED = re.compile(r"mission (\d+): (\w+).*, (\d+) telemetry samples")


def check(args):
    api = Api(args.api, args.token)
    with open(args.missions) as f:
        missions = {int(k): v for k, v in json.load(f).items()}
    sent = {}
    for path in args.agent_logs:
        with open(path) as log:
            for line in log:
                try:
                    event = json.loads(line)
                except ValueError:
                    continue
                if event.get("event") != "ended":
                    continue
                match = ENDED.match(event.get("msg", ""))
                if match:
                    sent[int(match.group(1))] = (match.group(2), int(match.group(3)))
    failures, samples, by_status = [], 0, {}
    for mission_id, entry in sorted(missions.items()):
        by_status[entry["status"]] = by_status.get(entry["status"], 0) + 1
        if entry["status"] != "completed":
            failures.append("mission %d on %s ended %s" % (mission_id, entry["robot"],
                                                           entry["status"]))
    for mission_id, (how, n) in sorted(sent.items()):
        status, report = api.call("GET", "/v1/missions/%d/report" % mission_id)
        if status != 200:
            failures.append("mission %d: report -> %d" % (mission_id, status))
            continue
        seq = report["seq"]
        ok = (report["sample_count"] == n and seq["min"] == 0 and seq["max"] == n - 1 and
              seq["contiguous"] and seq["missing"] == 0)
        samples += report["sample_count"]
        if not ok:
            failures.append("mission %d (%s): agent sent %d samples, stored %d, seq %s" %
                            (mission_id, how, n, report["sample_count"], json.dumps(seq)))
    missing_logs = [m for m, e in missions.items() if e["status"] == "completed" and m not in sent]
    for mission_id in missing_logs:
        failures.append("mission %d completed but no agent logged its end" % mission_id)
    completed = by_status.get("completed", 0)
    print("missions dispatched %d (%s); agents logged %d ends; %d telemetry samples checked" %
          (len(missions), ", ".join("%s %d" % kv for kv in sorted(by_status.items())), len(sent),
           samples))
    if completed == 0:
        failures.append("no mission completed")
    for failure in failures[:20]:
        print("  FAIL " + failure)
    print("telemetry: %s" % ("every sample stored exactly once" if not failures else
                             "%d problems" % len(failures)))
    return 1 if failures else 0


def main():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dispatch")
    c = sub.add_parser("check")
    for p in (d, c):
        p.add_argument("--api", required=True)
        p.add_argument("--token", required=True)
    d.add_argument("--field-id", type=int, required=True)
    d.add_argument("--robots", required=True)
    d.add_argument("--duration-s", type=float, required=True)
    d.add_argument("--out", required=True)
    c.add_argument("--missions", required=True)
    c.add_argument("agent_logs", nargs="+")
    args = parser.parse_args()
    if args.command == "dispatch":
        dispatch(args)
        return 0
    return check(args)


if __name__ == "__main__":
    sys.exit(main())
