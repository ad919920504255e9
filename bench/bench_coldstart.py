"""Cold start: each entry point's first run from an empty numba cache, and its next one.

    tools/isolated python bench/bench_coldstart.py [--rounds N] [--tree DIR ...]
                                                   [--skip rig] [--results FILE]

For each package tree (``--tree``, a checkout's root; default this one) and each round, in
fresh processes whose ``NUMBA_CACHE_DIR`` is a new, empty directory:

- ``simulate``: the wall time of ``drill-sim simulate config/paper_table1.yaml --duration
  60``, the README's first command;
- ``sweep``: from starting ``drill-sim sweep config/sweeps/paper_map.yaml --workers 2`` to
  the first row of its ``results.csv`` (then it is interrupted);
- ``rig``: from starting ``drill-sim-rig --ros-args --params-file config/paper_table1.yaml`` to the
  first ``joint_states`` message this process receives (ROS: run it under tools/isolated);

then each again with the cache the cold run filled (``warm``). The trees are measured in
turn within a round, so that a before/after pair shares the host's minutes. Prints one JSON
object (median and all samples, s) and with ``--results`` writes it with the host
described. Not part of ``make bench``: a round compiles every kernel three times.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from processes import stop  # bench/: on sys.path
from run_all import _command, _utc, host, write_atomically

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 300.0  # s: a start that takes longer counts as failed
PAPER = "config/paper_table1.yaml"
MAP = "config/sweeps/paper_map.yaml"


def _env(tree: Path, cache: Path) -> dict[str, str]:
    return dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=str(tree))


def _python(module: str, *args: str) -> list[str]:
    return [sys.executable, "-m", module, *args]


def simulate(tree: Path, cache: Path, work: Path) -> float:
    """Wall time of the paper case's ``drill-sim simulate`` (s)."""
    out = Path(tempfile.mkdtemp(dir=work)) / "bag"
    start = time.perf_counter()
    subprocess.run(_python("drill_sim_ros.cli", "simulate", str(tree / PAPER), "--duration",
                           "60", "--out", str(out)),
                   env=_env(tree, cache), cwd=work, check=True, timeout=TIMEOUT,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def sweep(tree: Path, cache: Path, work: Path) -> float:
    """Time from starting the paper map's sweep on two workers to its first result row (s)."""
    out = Path(tempfile.mkdtemp(dir=work)) / "map"
    results = out / "results.csv"
    start = time.perf_counter()
    proc = subprocess.Popen(_python("drill_sim_ros.cli", "sweep", str(tree / MAP), "--workers",
                                    "2", "--out", str(out)),
                            env=_env(tree, cache), cwd=work, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        while time.perf_counter() - start < TIMEOUT:
            if results.exists() and results.read_text().count("\n") >= 2:  # header + a row
                return time.perf_counter() - start
            if proc.poll() is not None:
                raise RuntimeError(f"the sweep exited with status {proc.returncode}")
            time.sleep(0.02)
        raise RuntimeError(f"no result row within {TIMEOUT:g} s")
    finally:
        stop(proc)


class _Probe:
    """A subscriber to ``joint_states`` in this process (ROS 2 is imported on first use)."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import JointState

        rclpy.init()
        self._rclpy = rclpy
        self.node = rclpy.create_node("coldstart_probe")
        self.first: float | None = None
        self.node.create_subscription(JointState, "/joint_states", self._on_message,
                                      qos_profile_sensor_data)

    def _on_message(self, _msg) -> None:
        if self.first is None:
            self.first = time.perf_counter()

    def rig(self, tree: Path, cache: Path, work: Path) -> float:
        """Time from starting the rig on the paper case to its first message here (s)."""
        self.first = None
        start = time.perf_counter()
        proc = subprocess.Popen(_python("drill_sim_ros.nodes.rig", "--ros-args",
                                        "--params-file", str(tree / PAPER)),
                                env=_env(tree, cache), cwd=work, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        try:
            while self.first is None and time.perf_counter() - start < TIMEOUT:
                if proc.poll() is not None:
                    raise RuntimeError(f"the rig exited with status {proc.returncode}")
                self._rclpy.spin_once(self.node, timeout_sec=0.02)
            if self.first is None:
                raise RuntimeError(f"no message within {TIMEOUT:g} s")
            return self.first - start
        finally:
            stop(proc)

    def close(self) -> None:
        self.node.destroy_node()
        self._rclpy.shutdown()


def _summary(samples: list[float]) -> dict:
    return {"median_s": round(statistics.median(samples), 2),
            "samples_s": [round(s, 2) for s in samples]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds (default 3)")
    parser.add_argument("--tree", type=Path, action="append",
                        help="a package tree to measure (repeat to alternate; default: this)")
    parser.add_argument("--skip", action="append", default=[],
                        choices=["simulate", "sweep", "rig"], help="leave a measurement out")
    parser.add_argument("--results", type=Path, help="also write the JSON with the host here")
    args = parser.parse_args()
    if args.rounds < 1:
        parser.error(f"--rounds: must be >= 1, got {args.rounds}")
    trees = [t.resolve() for t in (args.tree or [ROOT])]
    about = host()
    started = _utc()
    probe = _Probe() if "rig" not in args.skip else None
    measures = {"simulate": simulate, "sweep": sweep}
    if probe is not None:
        measures["rig"] = probe.rig
    for name in args.skip:
        measures.pop(name, None)
    label = {t: "this tree" if t == ROOT else t.name for t in trees}  # no paths in results
    command = _command()
    for tree in trees:
        command = command.replace(str(tree), f"<{label[tree]}>")
    samples = {label[t]: {m: {"cold": [], "warm": []} for m in measures} for t in trees}
    work = Path(tempfile.mkdtemp(prefix="coldstart-"))
    try:
        for _ in range(args.rounds):
            for name, measure in measures.items():
                for tree in trees:
                    cache = Path(tempfile.mkdtemp(dir=work, prefix="numba-"))
                    for kind in ("cold", "warm"):
                        samples[label[tree]][name][kind].append(measure(tree, cache, work))
                    shutil.rmtree(cache)
    finally:
        if probe is not None:
            probe.close()
        shutil.rmtree(work, ignore_errors=True)
    results = {tree: {name: {kind: _summary(s) for kind, s in kinds.items()}
                      for name, kinds in per.items()} for tree, per in samples.items()}
    results = {"trees": results, "targets_s": {"simulate": 5.0, "sweep": 15.0},
               "rounds": args.rounds}
    sys.stdout.write(json.dumps(results, indent=2) + "\n")
    if args.results is not None:
        document = {"host": {**about, "load_average_at_end": [
            round(x, 2) for x in os.getloadavg()]},
            "run": {"command": command, "started_utc": started, "finished_utc": _utc()},
            "results": results}
        write_atomically(args.results, json.dumps(document, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
