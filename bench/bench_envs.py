"""Learning environments' speed (``drill_sim_ros.envs``). Prints one JSON object.

    python bench/bench_envs.py [--quick] [--results FILE]

- ``StickSlip-v0`` as ``gymnasium.make`` gives it (with Gymnasium's wrappers) and the
  bare ``StickSlipEnv``: steps per second at ``control_dt`` 0.1 s (100 physics steps of
  1 ms each), and the rig-seconds per wall second that makes;
- ``StickSlipVectorEnv`` at K = 1, 16 and 256 rigs: rig-seconds per wall second per core
  (K·steps·control_dt over the wall time; one process, one core), against the batch
  kernel's own speed on the same rigs: ``physics.vector.advance_many`` called directly
  with the environment's arrays, 100 steps and 10 rows per call as in a step (the
  environment's Python around the kernel taken out), and in one long call without rows
  (the kernel alone). ``env_over_kernel`` is the environment's speed over the first.

Each figure is the median of interleaved repeats after an untimed run that loads the
compiled kernels; actions are drawn once, outside the timed loops. The environment is
``randomize: true`` (WOB, friction, setpoint drawn per rig), so the rigs stick and slip
at different instants. ``--results`` also writes the object with the host described (the
committed run is ``bench/results/envs.json``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from run_all import _command, _utc, host, write_atomically

import drill_sim_ros.envs  # noqa: F401  (registers the environments)
from drill_sim_ros.envs import StickSlipEnv, StickSlipVectorEnv
from drill_sim_ros.physics.vector import advance_many

CONTROL_DT = 0.1
WIDTHS = (1, 16, 256)


def _single(steps: int, repeats: int) -> dict:
    import gymnasium as gym

    envs = {"gymnasium_make": gym.make("drill_sim_ros/StickSlip-v0"),
            "bare_env": StickSlipEnv()}
    actions = np.random.default_rng(0).uniform(-5.0, 5.0, (steps, 1)).astype(np.float32)
    for env in envs.values():
        env.reset(seed=0)
        for a in actions[:50]:
            env.step(a)
    walls: dict[str, list[float]] = {name: [] for name in envs}
    for _ in range(repeats):
        for name, env in envs.items():
            env.reset(seed=1)
            start = time.perf_counter()
            for a in actions:  # the TimeLimit truncates at 300 steps: reset then
                if env.step(a)[3]:
                    env.reset()
            walls[name].append(time.perf_counter() - start)
    out = {}
    for name, times in walls.items():
        wall = statistics.median(times)
        out[name] = {"steps_per_s": round(steps / wall, 1),
                     "rig_seconds_per_wall_s": round(steps * CONTROL_DT / wall, 1),
                     "slowest_steps_per_s": round(steps / max(times), 1)}
    return out


def _kernel_call(env: StickSlipVectorEnv, nsteps: int, every: int, rows: np.ndarray) -> None:
    advance_many(env.rigs.batch, nsteps, every, rows)


def _vector(width: int, steps: int, repeats: int) -> dict:
    env = StickSlipVectorEnv(num_envs=width, max_episode_steps=10**9)
    kernel = StickSlipVectorEnv(num_envs=width, max_episode_steps=10**9)
    actions = np.random.default_rng(1).uniform(-5.0, 5.0, (steps, width, 1)).astype(np.float32)
    env.reset(seed=0)
    kernel.reset(seed=0)
    rig = kernel.rigs
    long_steps = steps * rig.steps
    long_rows = np.zeros((width, 1, rig.rows.shape[2]))
    for a in actions[:5]:
        env.step(a)
    _kernel_call(kernel, rig.steps, rig.every, rig.rows)
    _kernel_call(kernel, rig.steps, long_steps + 1, long_rows)
    walls: dict[str, list[float]] = {"env": [], "kernel_per_step": [], "kernel_alone": []}
    for _ in range(repeats):
        env.reset(seed=2)
        start = time.perf_counter()
        for a in actions:
            env.step(a)
        walls["env"].append(time.perf_counter() - start)
        kernel.reset(seed=2)
        start = time.perf_counter()
        for _ in range(steps):
            _kernel_call(kernel, rig.steps, rig.every, rig.rows)
        walls["kernel_per_step"].append(time.perf_counter() - start)
        kernel.reset(seed=2)
        start = time.perf_counter()
        _kernel_call(kernel, long_steps, long_steps + 1, long_rows)
        walls["kernel_alone"].append(time.perf_counter() - start)
    simulated = width * steps * CONTROL_DT
    out = {name: {"rig_seconds_per_wall_s_per_core": round(simulated / statistics.median(t), 1),
                  "slowest": round(simulated / max(t), 1)}
           for name, t in walls.items()}
    env_speed = out["env"]["rig_seconds_per_wall_s_per_core"]
    out["env_over_kernel"] = round(env_speed /
                                   out["kernel_per_step"]["rig_seconds_per_wall_s_per_core"], 3)
    out["env_over_kernel_alone"] = round(
        env_speed / out["kernel_alone"]["rig_seconds_per_wall_s_per_core"], 3)
    out["vector_steps_per_s"] = round(steps / statistics.median(walls["env"]), 1)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs")
    parser.add_argument("--results", type=Path, help="also write the JSON with the host here")
    args = parser.parse_args()
    repeats = 3 if args.quick else 5
    about = host()
    started = _utc()
    results = {"single": _single(600 if args.quick else 3000, repeats),
               "vector": {str(k): _vector(k, (100 if args.quick else 400) if k < 256 else
                                          (20 if args.quick else 60), repeats)
                          for k in WIDTHS},
               "control_dt_s": CONTROL_DT, "physics_rate_hz": 1000.0,
               "target_env_over_kernel": 0.5}
    text = json.dumps(results, indent=2) + "\n"
    sys.stdout.write(text)
    if args.results is not None:
        document = {"host": {**about, "load_average_at_end": [
            round(x, 2) for x in os.getloadavg()]},
            "run": {"quick": args.quick, "command": _command(), "started_utc": started,
                    "finished_utc": _utc()}, "results": results}
        write_atomically(args.results, json.dumps(document, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
