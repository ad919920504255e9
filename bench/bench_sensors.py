"""The rig's CPU with its instruments on (``sensors.enabled``) against off, at 1 kHz. One JSON
object.

    python bench/bench_sensors.py [--quick] [--seconds S] [--pairs N] [--results FILE]

Run it inside ``tools/isolated`` (``make bench`` does). The rig runs as its own process in
real time (``rate_hz`` and ``publish_rate_hz`` 1000), from the checkout this script belongs
to (``python -m drill_sim_ros.nodes.rig``), on two presets: the paper's case (two surface
channels) and ``config/drilling_motor.yaml`` (all six surface channels, the WOB in the
telemetry frame and the downhole memory). For each preset this process starts the rig with
sensors off and on in turn, ``--pairs`` times (off, on, off, on, ...), so that a drift of
the host's load falls on both alike, and takes the rig process's user+system CPU time over
``--seconds`` of wall time after a settling time (the rig's start-up and compiling are not
counted). The figure is the median CPU of each, % of one core, and their ratio; the target
is a ratio of at most 1.10. With ``--results`` the object also goes to that file.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

from bench_rig import Rig  # bench/: the script directory is on sys.path
from run_all import host

ROOT = Path(__file__).resolve().parents[1]
PRESETS = {"paper": None, "drilling_motor": ROOT / "config" / "drilling_motor.yaml"}
SETTLE_S = 8.0
TARGET_RATIO = 1.10


def rig_cpu(preset: Path | None, sensors: bool, seconds: float) -> float:
    """The rig's CPU over ``seconds`` after settling, % of one core."""
    cmd = [sys.executable, "-m", "drill_sim_ros.nodes.rig", "--ros-args"]
    if preset is not None:
        cmd += ["--params-file", str(preset)]
    params = ["rate_hz:=1000.0", "publish_rate_hz:=1000.0",
              f"sensors.enabled:={'true' if sensors else 'false'}"]
    rig = Rig(*params, command=cmd)
    try:
        time.sleep(SETTLE_S)
        if rig.proc.poll() is not None:
            raise RuntimeError(f"rig exited {rig.proc.returncode}")
        c0, t0 = rig.cpu_seconds(), time.monotonic()
        time.sleep(seconds)
        c1, t1 = rig.cpu_seconds(), time.monotonic()
    finally:
        rig.stop()
    return 100.0 * (c1 - c0) / (t1 - t0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs")
    parser.add_argument("--seconds", type=float, default=None)
    parser.add_argument("--pairs", type=int, default=None)
    parser.add_argument("--results", type=Path, default=None)
    args = parser.parse_args()
    seconds = args.seconds or (5.0 if args.quick else 20.0)
    pairs = args.pairs or (1 if args.quick else 3)
    out = {"rate_hz": 1000, "publish_rate_hz": 1000, "seconds_per_run": seconds,
           "pairs": pairs, "target_ratio": TARGET_RATIO, "presets": {}}
    for name, preset in PRESETS.items():
        runs: dict[str, list[float]] = {"off": [], "on": []}
        for _ in range(pairs):
            for state in ("off", "on"):
                runs[state].append(round(rig_cpu(preset, state == "on", seconds), 2))
        off, on = statistics.median(runs["off"]), statistics.median(runs["on"])
        out["presets"][name] = {
            "rig_cpu_percent_sensors_off": off, "rig_cpu_percent_sensors_on": on,
            "ratio_on_over_off": round(on / off, 3), "runs": runs,
            "within_target": on / off <= TARGET_RATIO}
    document = {"benchmark": "sensors", "host": host(), "results": out}
    text = json.dumps(document if args.results else out, indent=2) + "\n"
    sys.stdout.write(text)
    if args.results is not None:
        args.results.write_text(json.dumps(document, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
