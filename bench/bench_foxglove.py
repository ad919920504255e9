"""Foxglove bridge benchmark (a benchmark, not a test): prints one JSON object on stdout.

    python bench/bench_foxglove.py [--quick] [--seconds S] [--stall-seconds S]

Run it inside the network namespace wrapper (``make bench`` does): ``tools/isolated``.

The rig publishes every output at 1 kHz (``publish_rate_hz: 1000``, real time). Two bridge
sessions: the defaults (50 Hz per topic, 1024-message send buffer per client), and
``max_rate_hz: 1000`` (every message forwarded), each with:

1. one client subscribed to every channel and reading: the bridge's CPU % of one core and
   the messages per second the client receives per topic (target: CPU < 30 %).
2. the same client plus one that subscribes to every channel and then stops reading: the
   bridge's RSS every 5 s over ``--stall-seconds`` (default 60; --quick 15), which must stay
   flat (bounded by the send buffer), and how often the SDK reported that client's full queue.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

import psutil

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test" / "nodes" / "foxglove"))
from fox_client import FoxgloveClient  # the tests' independent protocol client
from processes import start, stop

RIG_PARAMS = """\
rig:
  ros__parameters:
    publish_rate_hz: 1000.0
"""
#: Bridge sessions: the defaults, and no rate limit so that a stalled client's backlog
#: outgrows the kernel's socket buffers within the run and the SDK's queue has to drop.
SESSIONS = {"default": [], "max_rate_1khz": ["max_rate_hz:=1000.0"]}


def _wait_for(log: Path, pattern: str, proc: subprocess.Popen, timeout: float = 60.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(pattern, log.read_text())
        if found:
            return found[1]
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    raise RuntimeError(f"{log.name}: no {pattern!r}:\n{log.read_text()[-1500:]}")


def _subscribe_all(client: FoxgloveClient, expected: int) -> None:
    deadline = time.monotonic() + 60
    while len(client.channels) < expected and time.monotonic() < deadline:
        client.poll(timeout=0.2)
    for i, topic in enumerate(sorted(client.channels), start=1):
        client.subscribe(topic, i)


class Reader(threading.Thread):
    """Keeps one client reading until ``stop``."""

    def __init__(self, client: FoxgloveClient) -> None:
        super().__init__(daemon=True)
        self.client = client
        self.done = threading.Event()

    def run(self) -> None:
        while not self.done.is_set():
            self.client.poll(timeout=0.1)

    def counts(self) -> Counter:
        topic_of = {i: t for i, t in enumerate(sorted(self.client.channels), start=1)}
        return Counter({topic_of.get(i, str(i)): len(m) for i, m in self.client.messages.items()})


def session(tmp: Path, name: str, params: list[str], seconds: float, stall: float) -> dict:
    """One bridge: a reading client for ``seconds`` (CPU, rates), then a stalled client too
    for ``stall`` seconds (RSS every 5 s, full-queue reports)."""
    log = tmp / f"{name}.log"
    bridge = start("drill_sim_ros.nodes.foxglove", log, "-p", "port:=0",
                    *(a for p in params for a in ("-p", p)))
    clients = []
    try:
        url = _wait_for(log, r"serving (ws://\S+:\d+)", bridge)
        reader_client = FoxgloveClient(url)
        clients.append(reader_client)
        _subscribe_all(reader_client, 8)
        reader = Reader(reader_client)
        reader.start()
        time.sleep(3.0)
        proc = psutil.Process(bridge.pid)
        before, cpu0, t0 = reader.counts(), proc.cpu_times(), time.monotonic()
        time.sleep(seconds)
        cpu1, t1, after = proc.cpu_times(), time.monotonic(), reader.counts()
        busy = (cpu1.user + cpu1.system) - (cpu0.user + cpu0.system)
        # Subscribes to everything, then never reads again (no pings of its own either).
        stalled = FoxgloveClient(url, keepalive=False)
        clients.append(stalled)
        _subscribe_all(stalled, 8)
        rss = []
        t_start = time.monotonic()
        while True:
            rss.append({"t_s": round(time.monotonic() - t_start),
                        "rss_mb": round(proc.memory_info().rss / 2**20, 1)})
            if time.monotonic() - t_start >= stall:
                break
            time.sleep(5.0)
        still = reader.counts()
        reader.done.set()
    finally:
        for c in clients:
            c.close()
        code = stop(bridge)
    text = log.read_text()
    return {
        "bridge_parameters": params or "defaults",
        "one_reading_client": {
            "seconds": round(t1 - t0, 1),
            "bridge_cpu_percent": round(100 * busy / (t1 - t0), 1),
            "received_per_second": {t: round((after[t] - before[t]) / (t1 - t0), 1)
                                    for t in sorted(after)},
        },
        "plus_one_stalled_client": {
            "seconds": stall,
            "bridge_rss_mb": [f"{r['t_s']} s: {r['rss_mb']}" for r in rss],
            "rss_growth_mb": round(rss[-1]["rss_mb"] - rss[0]["rss_mb"], 1),
            "outbox_full_reports": text.count("outbox for client"),
            "reading_client_still_served": sum(still.values()) > sum(after.values()),
        },
        "bridge_exit": code,
    }


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seconds", type=float, default=None, help="CPU window (default 30)")
    parser.add_argument("--stall-seconds", type=float, default=None)
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    seconds = args.seconds or (10.0 if args.quick else 30.0)
    stall = args.stall_seconds or (15.0 if args.quick else 60.0)
    result: dict = {"rig_publish_rate_hz": 1000}
    with tempfile.TemporaryDirectory(prefix="bench_foxglove_") as tmp_name:
        tmp = Path(tmp_name)
        (tmp / "rig.yaml").write_text(RIG_PARAMS)
        rig = start("drill_sim_ros.nodes.rig", tmp / "rig.log", "--params-file",
                     str(tmp / "rig.yaml"))
        try:
            _wait_for(tmp / "rig.log", r"(rig: real time)", rig)
            for name, params in SESSIONS.items():
                print(f"bench_foxglove: {name}", file=sys.stderr, flush=True)
                result[name] = session(tmp, name, params, seconds, stall)
        finally:
            stop(rig)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
