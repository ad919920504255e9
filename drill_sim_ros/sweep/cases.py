"""Running cases: one chunk of a sweep in whichever process gets it (pool or Dask worker).

A case's metrics come from the batch path (``physics.batch``): with no controller one
compiled run per case (two cases at a time where they pair), with a controller
``control.loop.closed_loop`` at its control rate.
A case the model rejects (a combination of values that fails validation) returns a row with
the error instead of metrics.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from ..catalogue import whole_steps
from ..control.controller import Settings
from ..control.loop import closed_loop
from ..physics.batch import case_metrics, pair_metrics
from ..physics.config import RigConfig
from .spec import Sweep, case_inputs

__all__ = ["DRILLING_METRICS", "METRICS", "metric_names", "run_case", "run_chunk"]

#: Result columns after the case's axis values and start condition (SI units).
METRICS = ("stick_slip_index", "stick_fraction", "peak_over_top_drive_speed", "period_s",
           "mean_bit_speed_rad_s", "mean_surface_torque_nm", "max_surface_torque_nm")
#: ... and, when the base rig has axial dynamics, the window's mean ROP (m/s) and WOB (N)
#: and the share of it the bit spends on bottom (below 1: bit bounce).
DRILLING_METRICS = ("rop_m_s", "wob_n", "on_bottom_fraction")


def metric_names(sweep: Sweep) -> tuple[str, ...]:
    """The metric columns of ``sweep``'s results."""
    return METRICS + (DRILLING_METRICS if sweep.base.get("axial.enabled") else ())


def run_case(sweep: Sweep, case: dict[str, Any]) -> dict[str, Any]:
    """The result row of one case: the case, its metrics and ``error`` ("" if none)."""
    try:
        config, loop = _inputs(sweep, case)
    except (ValueError, ArithmeticError) as exc:
        return _row(sweep, case, exc)
    return _alone(sweep, case, config, loop)


def run_chunk(sweep: Sweep, cases: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Result rows of a chunk of cases, in order. Cases without a controller run two at a
    time (``physics.batch.pair_metrics``: the same metrics as one at a time), each with the
    next one of the same drive, rate and chain."""
    rows: list[dict[str, Any]] = [{}] * len(cases)
    batch = []  # (index, config) of the cases without a controller
    for i, case in enumerate(cases):
        try:
            config, loop = _inputs(sweep, case)
        except (ValueError, ArithmeticError) as exc:
            rows[i] = _row(sweep, case, exc)
            continue
        if loop is None:
            batch.append((i, config))
        else:
            rows[i] = _alone(sweep, case, config, loop)
    batch.sort(key=lambda item: _pair_key(item[1]))  # stable: neighbours that can pair
    if len(batch) % 2:
        i, config = batch.pop()
        rows[i] = _alone(sweep, cases[i], config, None)
    for (i, a), (j, b) in zip(batch[0::2], batch[1::2], strict=True):
        try:
            metrics = pair_metrics((a, b), sweep.duration, sweep.window,
                                   (cases[i]["initial"], cases[j]["initial"]))
        except (ValueError, ArithmeticError):  # each case alone, for its own error
            rows[i], rows[j] = (_alone(sweep, cases[i], a, None),
                                _alone(sweep, cases[j], b, None))
            continue
        rows[i], rows[j] = _row(sweep, cases[i], metrics[0]), _row(sweep, cases[j], metrics[1])
    return rows


def _pair_key(config: RigConfig) -> tuple:
    """What decides whether two cases pair (``RigModel.pairs_with``) and is known from the
    configuration: axial dynamics, the number of inertias, the drive model and the rate (a
    sweep over ``drive.mode`` alternates drives from one case to the next)."""
    return (config.axial is not None, len(config.chain.inertia), config.values["drive.mode"],
            config.rate_hz)


def _alone(sweep: Sweep, case: dict[str, Any], config: RigConfig,
           loop: Callable | None) -> dict[str, Any]:
    """The result row of a case run by itself."""
    try:
        metrics = case_metrics(config, sweep.duration, sweep.window, case["initial"],
                               loop=loop)
    except (ValueError, ArithmeticError) as exc:
        return _row(sweep, case, exc)
    return _row(sweep, case, metrics)


def _inputs(sweep: Sweep, case: dict[str, Any]) -> tuple[RigConfig, Callable | None]:
    """A case's rig configuration and its controller loop (None without a controller);
    ConfigError if the model rejects the combination."""
    rig, ctl = case_inputs(sweep, case)
    config = RigConfig.from_params(rig)
    if ctl is None:
        return config, None
    settings = Settings.from_values(ctl)
    every = whole_steps("controller.control_rate_hz", settings["control_rate_hz"],
                        config.rate_hz)
    values = settings.values

    def loop(model, duration):
        return closed_loop(duration, values, every=every, model=model)
    return config, loop


def _row(sweep: Sweep, case: dict[str, Any], outcome: dict | Exception) -> dict[str, Any]:
    """A case's result row from its metrics, or from the error that stopped it."""
    row = dict(case)
    if isinstance(outcome, Exception):
        row.update({name: math.nan for name in metric_names(sweep)})
        row["error"] = " ".join(str(outcome).split()) or type(outcome).__name__
        return row
    row.update({name: outcome[name] for name in metric_names(sweep)})
    row["error"] = ""
    return row
