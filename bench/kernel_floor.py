"""The least one 1 ms step of the paper case costs on the host, for ``bench_sweep.py`` to
print beside the batch kernel (ns per step, medians of interleaved runs of the steady slip at
50 rad/s). The batch figure depends on the host's speed; its ratio to these floors does much
less, so the two are read together.

- ``minimal_rk4``: the RK4 step of eq. (6) with the paper's parameters compiled in as
  constants (ws = 1 and the products fold away), ideal top drive, bit slipping forward; no
  event check, no rows: the least arithmetic a step of eq. (6) needs. Like the integrator
  it skips the Stribeck exponential where the friction equals M0 to double precision
  (``flat_ratio``): at 50 rad/s it has none to compute.
- ``register_step``: the integrator's own two-inertia step (``_rk4_two``) in a loop: the
  kernel's arithmetic with the parameters at run time, still without events or rows.

    python bench/kernel_floor.py
"""

from __future__ import annotations

import json
import math
import statistics
import time

import numpy as np
from numba import njit

from drill_sim_ros.physics import RigConfig
from drill_sim_ros.physics.batch import steady_state
from drill_sim_ros.physics.friction import flat_ratio
from drill_sim_ros.physics.integrator import _rk4_two, copy_vector
from drill_sim_ros.physics.model import RigModel

#: Table 1's Ma and M0, and the bit speed beyond which the Stribeck term is M0 exactly
MA, M0 = 57950.0, 37000.0
FLAT = flat_ratio(MA, M0)


@njit(cache=True)
def _friction(w):
    return M0 if w > FLAT else M0 + (MA - M0) * math.exp(-w)


@njit(cache=True)
def _minimal(n, h, th_td, th_b):
    jb, k, b, w_td = 388.0, 432.0, 18.0, 50.0
    w_b = w_td
    for _ in range(n):
        a1 = (k * (th_td - th_b) - b * w_b - _friction(w_b)) / jb
        w2, t2, td2 = w_b + 0.5 * h * a1, th_b + 0.5 * h * w_b, th_td + 0.5 * h * w_td
        a2 = (k * (td2 - t2) - b * w2 - _friction(w2)) / jb
        w3, t3 = w_b + 0.5 * h * a2, th_b + 0.5 * h * w2
        a3 = (k * (td2 - t3) - b * w3 - _friction(w3)) / jb
        w4, t4, td4 = w_b + h * a3, th_b + h * w3, th_td + h * w_td
        a4 = (k * (td4 - t4) - b * w4 - _friction(w4)) / jb
        th_b += h / 6.0 * (w_b + 2.0 * w2 + 2.0 * w3 + w4)
        w_b += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        th_td = td4
    return w_b


@njit(cache=True, _nrt=False)
def _register(x, n, h, inertia, stiffness, damping, ground, fr, drive, ctl, trial):
    for _ in range(n):
        _rk4_two(x, h, 1, inertia, stiffness, damping, ground, fr, drive, ctl, trial)
        copy_vector(trial, x)
    return x[3]


def floor(steps: int = 1_000_000, repeats: int = 9) -> dict:
    """ns per step of both loops (medians and minima of ``repeats`` interleaved runs)."""
    model = RigModel(RigConfig.from_params())
    angles, speeds = steady_state(model.config, 50.0)
    x0 = np.array([*angles, *speeds, 0.0])
    inputs = model.kernel_inputs()
    args = (*inputs.chain, inputs.fr, inputs.drive, inputs.ctl, np.empty(5))
    _minimal(10, 1e-3, angles[0], angles[1])
    _register(x0.copy(), 10, 1e-3, *args)
    times: dict[str, list[float]] = {"minimal_rk4": [], "register_step": []}
    for _ in range(repeats):
        start = time.perf_counter()
        minimal = _minimal(steps, 1e-3, angles[0], angles[1])
        times["minimal_rk4"].append(time.perf_counter() - start)
        x = x0.copy()
        start = time.perf_counter()
        register = _register(x, steps, 1e-3, *args)
        times["register_step"].append(time.perf_counter() - start)
        for name, bit in (("minimal_rk4", minimal), ("register_step", register)):
            if not abs(bit - 50.0) < 1e-3:  # both loops must have stayed in steady slip
                raise RuntimeError(f"{name} left steady slip: bit at {bit:g} rad/s")
    return {name: {"median_ns_per_step": statistics.median(t) / steps * 1e9,
                   "min_ns_per_step": min(t) / steps * 1e9} for name, t in times.items()}


if __name__ == "__main__":
    print(json.dumps(floor(), indent=2))
