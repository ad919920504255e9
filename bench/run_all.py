"""`make bench`: run every bench/bench_*.py and print their JSON as one object.

    python bench/run_all.py [--quick] [--only NAME ...] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXECUTORS = ("events", "single_threaded")


def executors(results: dict) -> dict:
    """The executor comparison from the rig and recorder benches, per executor: lockstep,
    controller and floor medians, the recorder's zero-loss Float64 rate (zstd), its CPU and
    loss at the rig's full output and the bare subscriber's CPU there (whatever ran; None for
    what did not)."""
    def get(tree, *keys):
        for key in keys:
            tree = tree.get(key) if isinstance(tree, dict) else None
        return tree

    out = {}
    for e in EXECUTORS:
        rig_bag = get(results, "recorder", "rig_1khz", e) or {}
        out[e] = {
            "lockstep_control_steps_per_s": get(results, "rig", "lockstep", e,
                                                "median_control_steps_per_s"),
            "controller_cpu_percent": get(results, "rig", "controller_1khz_inputs", e,
                                          "median_controller_cpu_percent_of_one_core"),
            "lockstep_floor_control_steps_per_s": get(results, "rig", "lockstep_floor", e,
                                                      "median_control_steps_per_s"),
            "echo_floor_round_trips_per_s": get(results, "rig", "echo_floor", e,
                                                "median_round_trips_per_s"),
            "recorder_float64_zero_loss_per_s": get(results, "recorder", "throughput",
                                                    f"{e}/zstd", "max_zero_loss_rate"),
            "recorder_rig_1khz_cpu_percent": (rig_bag.get("samples") or [{}])[-1].get(
                "recorder_cpu_percent"),
            "recorder_rig_1khz_lost": rig_bag.get("joint_states_lost"),
            "bare_subscriber_rig_1khz_cpu_percent": get(rig_bag, "floor_bare_subscriber",
                                                        "subscriber_cpu_percent"),
        }
    return out


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--only", nargs="*", default=None, help="e.g. physics rig recorder")
    parser.add_argument("--out", type=Path, help="also write the JSON here")
    args = parser.parse_args()
    results, failed = {}, []
    for script in sorted(HERE.glob("bench_*.py")):
        name = script.stem.removeprefix("bench_")
        if args.only is not None and name not in args.only:
            continue
        print(f"bench: {name} ...", file=sys.stderr, flush=True)
        cmd = [sys.executable, str(script)] + (["--quick"] if args.quick else [])
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            failed.append(name)
            results[name] = {"error": proc.stderr.strip().splitlines()[-1:] or ["failed"]}
            continue
        results[name] = json.loads(proc.stdout)
    results["executors"] = executors(results)  # side by side, from the runs above
    text = json.dumps(results, indent=2)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
