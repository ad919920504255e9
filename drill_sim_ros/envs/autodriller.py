"""``drill_sim_ros/AutoDriller-v0``: drilling with the block and the top drive."""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..catalogue import METRIC_RATE
from ..paramfile import load_param_file
from ..physics import AXIAL_COLUMN, HYDRAULIC_COLUMN, Commands
from ..physics.errors import ConfigError, StateError
from ..rig_parameters import RigSettings
from ..runtime import Rig
from ..surface_wob import SurfaceWob
from .render import Traces

__all__ = ["OBSERVED", "AutoDrillerEnv", "preset_path"]

#: The observation's entries, SI units: hook load (N), WOB as the auto-driller measures it
#: (N, by the driller's zero of :mod:`drill_sim_ros.surface_wob`), surface torque (N·m),
#: top-drive speed (rad/s), ROP (m/s), bit depth below the starting hole depth (m, negative
#: off bottom).
OBSERVED = ("hook_load", "wob", "string_torque", "top_drive_speed", "rop", "depth")
_TRACES = (("rop", "ROP (m/s)"), ("wob", "WOB (N)"), ("bit_speed", "bit speed (rad/s)"),
           ("string_torque", "surface torque (N·m)"))


def preset_path(name: str) -> Path:
    """A rig preset of ``config/`` from the source tree, else the installed share
    directory."""
    here = Path(__file__).resolve().parents[2] / "config" / name
    return here if here.exists() else Path(sys.prefix, "share", "drill_sim_ros", "config",
                                           name)


class AutoDrillerEnv(gym.Env):
    """Drill fast without stick-slip, within a torque and a WOB limit.

    ## Description

    The axial-torsional rig of ``drill_sim_ros.physics`` (axial and torsional chains, the
    hoist, the Detournay bit-rock law; the mud motor and hydraulics when the rig file
    enables them), by default ``config/drilling_vertical.yaml`` (a 10-element string in a
    vertical well, the bit 1 m off bottom). A policy plays the auto-driller and the
    driller: every ``control_dt`` s it sets the block speed and the top-drive speed.

    ## Action Space

    ``Box(shape=(2,), float32)``: the block speed setpoint (m/s, positive lowers the
    block) in [-``hoist.max_block_speed``, ``hoist.max_block_speed``] and the top-drive
    speed setpoint (rad/s) in [0, ``drive.max_speed``]. Actions outside are clipped.

    ## Observation Space

    ``Box(-inf, inf, shape=(6,), float32)``, SI units: the hook load (N), the WOB as the
    auto-driller measures it (N: the off-bottom hook load less the hook load, the
    off-bottom hook load by the driller's rule of :mod:`drill_sim_ros.surface_wob`, taken
    at 100 Hz from the rig's rows whenever the bit is off bottom, the string rotating
    steadily, the block still and the pumps steady for its zero time; until then the
    hanging string's at reset),
    the surface string torque (N·m), the top-drive speed (rad/s), the ROP (m/s) and the
    bit depth below the starting hole depth (m, negative off bottom), each at the end of
    the control period.

    ## Rewards

    Per step, with means over the period at 100 Hz: r = ROP/``rop_scale`` -
    ``stick_slip_weight``·mean(|ω_b - ω_td|)/max(ω_td, 1 rad/s) -
    ``limit_weight``·(max(0, τ - ``torque_limit``)/``torque_limit`` + max(0, W -
    ``wob_limit``)/``wob_limit``), τ the surface torque and W the bit's WOB. Defaults:
    ``rop_scale`` 0.01 m/s, weights 1 and 10, ``torque_limit`` 15 kN·m, ``wob_limit``
    150 kN. ``info`` carries the period's ``rop`` (m/s), ``wob`` (N), ``stick_fraction``,
    ``mean_bit_speed`` (rad/s), ``stuck_time`` (s) and ``time`` (s).

    ## Starting State

    The rig file's: hanging at rest off bottom at t = 0, block still.

    ## Episode End

    Terminated when the top drive stalls (its speed below 0.1 rad/s with a command above
    1 rad/s), when the bit has been stuck for longer than ``stuck_time`` (default 5 s)
    without a break, or when the state stops being finite (reward -10). Truncated after
    ``max_episode_steps`` steps (600 by the registration: 60 s).

    ## Arguments

    ``gymnasium.make("drill_sim_ros/AutoDriller-v0", rig_file=None, rig=None,
    control_dt=0.1, rop_scale=0.01, stick_slip_weight=1.0, limit_weight=10.0,
    torque_limit=15000.0, wob_limit=150000.0, stuck_time=5.0, render_mode=None)``;
    ``rig_file`` needs ``axial.enabled: true``; ``rig`` is a dict of parameter changes.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, rig_file: str | None = None, rig: Mapping[str, Any] | None = None,
                 control_dt: float = 0.1, rop_scale: float = 0.01,
                 stick_slip_weight: float = 1.0, limit_weight: float = 10.0,
                 torque_limit: float = 15000.0, wob_limit: float = 150000.0,
                 stuck_time: float = 5.0, render_mode: str | None = None) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        path = rig_file if rig_file is not None else preset_path("drilling_vertical.yaml")
        params = load_param_file(path)
        params.update(rig or {})
        self.config = RigSettings.from_params(params).config
        if self.config.axial is None:
            raise ConfigError("axial.enabled", "AutoDriller-v0 needs the axial-torsional rig")
        self.steps = round(control_dt * self.config.rate_hz)
        self.every = round(self.config.rate_hz / METRIC_RATE)
        if self.steps < 1 or self.steps % self.every or \
                abs(self.steps / self.config.rate_hz - control_dt) > 1e-9:
            raise ConfigError("control_dt", "must be a multiple of 10 ms and of 1/rate_hz")
        self.control_dt = control_dt
        self.weights = (rop_scale, stick_slip_weight, limit_weight, torque_limit, wob_limit)
        self.stuck_limit = stuck_time
        values = self.config.values
        block, speed = values["hoist.max_block_speed"], values["drive.max_speed"]
        self.action_space = spaces.Box(np.array([-block, 0.0], dtype=np.float32),
                                       np.array([block, speed], dtype=np.float32))
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVED),),
                                            dtype=np.float32)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / control_dt)}
        self._traces = Traces(_TRACES, 20.0, METRIC_RATE) if render_mode else None
        self.rig = Rig(self.config)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.rig.reset()
        out = np.asarray(self.rig.outputs())
        self._hook_zero = SurfaceWob(zero=float(out[AXIAL_COLUMN["hook_load"]]))
        self._depth0 = float(out[AXIAL_COLUMN["hole_depth"]])
        self._stuck_for = 0.0
        if self._traces is not None:
            self._traces.clear()
            self._trace(out[None, :])
        return self._observe(out), {"time": 0.0, "stuck_time": 0.0}

    def _observe(self, out: np.ndarray) -> np.ndarray:
        c = AXIAL_COLUMN
        return np.array([out[c["hook_load"]], self._hook_zero.wob(out[c["hook_load"]]),
                         out[c["string_torque"]], out[c["top_drive_speed"]], out[c["rop"]],
                         out[c["bit_depth"]] - self._depth0], dtype=np.float32)

    def step(self, action):
        low, high = self.action_space.low, self.action_space.high
        block, speed = np.clip(np.asarray(action, dtype=float).reshape(2), low, high)
        self.rig.command("action", Commands(block_speed=float(block),
                                            speed_setpoint=float(speed)))
        try:
            rows = self.rig.run(self.steps, self.every)
        except StateError as exc:
            out = np.asarray(self.rig.model.outputs())  # at the last finite state
            return self._observe(out), -10.0, True, False, {"fault": str(exc)}
        if self._traces is not None:
            self._trace(rows)
        self._zero(rows)
        c = AXIAL_COLUMN
        rop_scale, ss_weight, limit_weight, torque_limit, wob_limit = self.weights
        rop = float(np.mean(rows[:, c["rop"]]))
        top = rows[:, c["top_drive_speed"]]
        slip = float(np.mean(np.abs(rows[:, c["bit_speed"]] - top) / np.maximum(top, 1.0)))
        torque = float(np.max(rows[:, c["string_torque"]]))
        wob = float(np.max(rows[:, c["wob"]]))
        reward = rop / rop_scale - ss_weight * slip - limit_weight * (
            max(0.0, torque - torque_limit) / torque_limit + max(0.0, wob - wob_limit) / wob_limit)
        for stuck in rows[:, c["stuck"]]:
            self._stuck_for = self._stuck_for + 1.0 / METRIC_RATE if stuck > 0.5 else 0.0
            if self._stuck_for > self.stuck_limit:
                break
        out = rows[-1]
        stalled = abs(out[c["top_drive_speed"]]) < 0.1 and speed > 1.0
        terminated = bool(stalled or self._stuck_for > self.stuck_limit)
        info = {"rop": rop, "wob": float(np.mean(rows[:, c["wob"]])),
                "stick_fraction": float(np.mean(rows[:, c["stuck"]] > 0.5)),
                "mean_bit_speed": float(np.mean(rows[:, c["bit_speed"]])),
                "stuck_time": self._stuck_for, "time": float(out[c["time"]])}
        return self._observe(out), float(reward), terminated, False, info

    def _zero(self, rows: np.ndarray) -> None:
        """The period's rows to the surface WOB's zero."""
        c = HYDRAULIC_COLUMN
        flow = rows[:, c["flow_rate"]] if self.config.hydraulics is not None else None
        for i, row in enumerate(rows):
            self._hook_zero.sample(
                float(row[c["time"]]), float(row[c["hook_load"]]),
                off_bottom=bool(row[c["bit_depth"]] < row[c["hole_depth"]]),
                speed=float(row[c["top_drive_speed"]]),
                block_speed=float(row[c["block_speed"]]),
                flow=None if flow is None else float(flow[i]))

    def _trace(self, rows: np.ndarray) -> None:
        c = AXIAL_COLUMN
        self._traces.add(rows[:, c["time"]], **{name: rows[:, c[name]] for name, _ in _TRACES})

    def render(self):
        if self._traces is None:
            return None
        return self._traces.frame("AutoDriller-v0")
