"""K torsional rigs for the learning environments, stepped by one compiled call.

``TorsionalRigs`` holds K rigs of one rig parameter file (the torsional model, no axial
dynamics), each with its own WOB, friction coefficients and speed setpoint, as one
``physics.vector.RigBatch``, and advances them one control period at a time through
``physics.vector.advance_many``. It assembles
the observations (``control.policy.ObservationWindow``), turns actions into commands
(``control.policy.ActionMap``) and computes the rewards and metrics. It imports no
gymnasium: ``StickSlipEnv`` (K = 1) and ``StickSlipVectorEnv`` wrap it.

A rig's numbers depend only on its own seed and actions: its random draws come from its own
generator, and every operation on the K rigs is element by element or a loop over rigs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ..catalogue import METRIC_RATE
from ..control.policy import ActionMap, ObservationSpec, ObservationWindow
from ..paramfile import load_param_file
from ..physics import COLUMN, RigConfig, RigModel
from ..physics.errors import ConfigError
from ..physics.vector import C_SPEED, C_TORQUE, RigBatch, advance_many
from ..rig_parameters import RigSettings

__all__ = ["PAPER_WOB", "Randomization", "TorsionalRigs", "rig_config"]

#: The paper's case with the bit friction from WOB (``config/paper_wob.yaml``): Ma = mu_s R
#: WOB and M0 = mu_c R WOB with R = 0.108 m, mu_s = 0.8, mu_c = 0.5108 and WOB = 670.718 kN
#: give Table 1's Ma = 57950 N·m and M0 = 37000 N·m.
PAPER_WOB = {"friction.bit_radius": 0.108, "friction.static_coefficient": 0.8,
             "friction.coulomb_coefficient": 0.5108, "friction.wob": 670718.0}


@dataclass(frozen=True)
class Randomization:
    """Ranges drawn at each reset (uniform): the WOB and the two friction coefficients as
    factors of the rig file's, the speed setpoint in rad/s."""

    wob: tuple[float, float] = (0.7, 1.3)
    friction: tuple[float, float] = (0.9, 1.1)
    setpoint: tuple[float, float] = (35.0, 65.0)


def rig_config(rig_file: str | None, rig: Mapping[str, Any] | None,
               drive_mode: str) -> RigConfig:
    """The model of a rig parameter file (None: the paper's case with friction from WOB)
    with the changes ``rig`` and ``drive.mode``; ConfigError names a bad value."""
    params = dict(PAPER_WOB) if rig_file is None else load_param_file(rig_file)
    params.update(rig or {})
    params["drive.mode"] = drive_mode
    config = RigSettings.from_params(params).config
    if config.axial is not None:
        raise ConfigError("axial.enabled", "StickSlip-v0 runs the torsional rig: use "
                                           "AutoDriller-v0 for the axial-torsional one")
    if config.friction.bit_radius <= 0.0:
        raise ConfigError("friction.bit_radius", "must be > 0: the environment takes the "
                                                 "friction from WOB")
    return config


class TorsionalRigs:
    """K rigs of ``config`` advanced ``control_dt`` s per step (see the module docstring)."""

    def __init__(self, config: RigConfig, rigs: int, spec: ObservationSpec,
                 actions: ActionMap, randomize: Randomization | None,
                 torque_rate_weight: float = 0.01, metrics_window: float = 10.0) -> None:
        self.config, self.rigs, self.spec, self.actions = config, rigs, spec, actions
        self.randomize = randomize
        self.torque_rate_weight = torque_rate_weight
        self.every = round(config.rate_hz / METRIC_RATE)
        self.steps = round(spec.control_dt * config.rate_hz)
        if self.steps < 1 or abs(self.steps / config.rate_hz - spec.control_dt) > 1e-9:
            raise ConfigError("control_dt", f"must be a multiple of 1/rate_hz = "
                                            f"{1.0 / config.rate_hz:g} s")
        if self.steps % self.every:
            raise ConfigError("control_dt", f"must be a multiple of {1.0 / METRIC_RATE:g} s")
        self._model = RigModel(config)  # each reset's rig, loaded into the batch
        self.batch = RigBatch.like(self._model, rigs)
        self.rows = np.zeros((rigs, self.steps // self.every, len(COLUMN)))
        self.setpoint = np.zeros(rigs)
        self.wob = np.zeros(rigs)
        self.last_action = np.zeros(rigs)
        self.window = ObservationWindow(spec, rigs)
        self.outputs = np.zeros((rigs, len(COLUMN)))
        self.rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(rigs)]
        periods = max(1, round(metrics_window / spec.control_dt))
        self._ring = np.zeros((4, rigs, periods))  # max, min, mean bit speed, stuck share
        self._filled = np.zeros(rigs, dtype=np.int64)
        self._slot = 0  # the ring's newest column
        self._stats = np.zeros((rigs, N_STATS))

    # ---------------------------------------------------------------- reset
    def reset(self, k: int, rng: np.random.Generator | None = None,
              options: Mapping[str, Any] | None = None) -> None:
        """Rig ``k`` back to rest at t = 0 with new draws from ``rng`` (default: its own
        generator, continued), or ``options``: ``wob`` N, ``setpoint`` rad/s, ``friction``
        factor, each overriding its draw."""
        if rng is not None:
            self.rngs[k] = rng
        rng, options = self.rngs[k], dict(options or {})
        values = self.config.values
        wob, setpoint, factor = values["friction.wob"], values["drive.speed_setpoint"], 1.0
        if self.randomize is not None:
            r = self.randomize
            wob *= rng.uniform(*r.wob)
            factor = rng.uniform(*r.friction)
            setpoint = rng.uniform(*r.setpoint)
        wob = float(options.pop("wob", wob))
        setpoint = float(options.pop("setpoint", setpoint))
        factor = float(options.pop("friction", factor))
        if options:
            raise ValueError(f"unknown reset option {sorted(options)[0]!r} "
                             f"(have wob, setpoint, friction)")
        config = self.config
        if factor != 1.0:
            config = config.with_updates({
                "friction.static_coefficient": values["friction.static_coefficient"] * factor,
                "friction.coulomb_coefficient": values["friction.coulomb_coefficient"] * factor})
        changes = {"friction.wob": wob}
        if self.actions.mode == "speed":
            changes["drive.speed_setpoint"] = setpoint
        model = self._model
        model.reset(config.with_updates(changes))
        self.batch.load(k, model)
        self.setpoint[k] = setpoint
        self.wob[k] = wob
        self.last_action[k] = 0.0
        self.outputs[k] = model.outputs()
        self._filled[k] = 0
        self._stats[k] = 0.0
        self.window.reset(self._samples(k), self.setpoint[k: k + 1], slice(k, k + 1))

    def _samples(self, k: int | slice = slice(None)) -> np.ndarray:
        """Rows of control.policy.SAMPLE_FIELDS from the latest outputs."""
        out = np.atleast_2d(self.outputs[k])
        return out[:, [COLUMN["string_torque"], COLUMN["top_drive_speed"],
                       COLUMN["bit_speed"]]]

    # ---------------------------------------------------------------- stepping
    def step(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One control period for every rig: (rewards, faulted, commands). A rig whose
        state stops being finite is held at its last finite state and flagged."""
        action = np.asarray(action, dtype=float).reshape(self.rigs, -1)[:, 0]
        command = self.actions.command(action, self.setpoint)
        batch = self.batch
        batch.ctl[:, C_SPEED if self.actions.mode == "speed" else C_TORQUE] = command
        before, modes = batch.x.copy(), batch.modes.copy()
        advance_many(batch, self.steps, self.every, self.rows)
        finite = np.isfinite(batch.x).all(axis=1) & np.isfinite(self.rows).all(axis=(1, 2))
        faulted = ~finite
        if faulted.any():  # back to the last finite state, its outputs held over the period
            batch.x[faulted], batch.modes[faulted] = before[faulted], modes[faulted]
            self.rows[faulted] = self.outputs[faulted][:, None, :]
        self.outputs[:] = self.rows[:, -1]
        self.window.push(self._samples(), self.setpoint)
        self._record()
        rewards = self._rewards(np.clip(action, self.actions.low, self.actions.bound))
        rewards[faulted] = -2.0
        return rewards, faulted, command

    def _rewards(self, action: np.ndarray) -> np.ndarray:
        """-(mean |ω_b - ω_sp| / ω_sp over the period) - w·(Δa / bound)², per rig."""
        error = self._stats[:, S_ERROR] / np.maximum(self.setpoint, 1.0)
        rate = (action - self.last_action) / self.actions.bound
        self.last_action = action
        return -error - self.torque_rate_weight * rate * rate

    def _record(self) -> None:
        """The last period's bit-speed statistics into the metrics ring, and the window's
        metrics from it (``_period_stats``)."""
        self._slot = (self._slot + 1) % self._ring.shape[2]
        _period_stats(self.rows, self.setpoint, self._ring, self._slot, self._filled,
                      self._stats)

    def metrics(self) -> dict[str, np.ndarray]:
        """Per rig, over the periods of the metrics window since its reset: the SSI of the
        bit speed (physics.metrics' convention; 0 before the first period, inf while the
        bit has not turned), the stick fraction and the mean bit speed (rad/s); and the
        last period's mean bit speed."""
        st = self._stats
        fresh = self._filled == 0
        out = {"stick_slip_index": st[:, S_SSI].copy(), "stick_fraction": st[:, S_STUCK].copy(),
               "mean_bit_speed": st[:, S_MEAN].copy(),
               "period_mean_bit_speed": st[:, S_PERIOD_MEAN].copy()}
        for value in out.values():
            value[fresh] = 0.0
        return out

    @property
    def time(self) -> np.ndarray:
        """Each rig's simulated time, s."""
        return self.batch.time



#: Columns of ``TorsionalRigs._stats``: the period's mean |ω_b - ω_sp| (rad/s), and over
#: the metrics window the SSI, the stick fraction, the mean bit speed (rad/s); the
#: period's mean bit speed (rad/s).
S_ERROR, S_SSI, S_STUCK, S_MEAN, S_PERIOD_MEAN = range(5)
N_STATS = 5
_BIT, _STUCK = COLUMN["bit_speed"], COLUMN["stuck"]


@njit(cache=True)
def _period_stats(rows, setpoint, ring, slot, filled, stats):
    """Per rig, in a fixed order: the period's rows (K, R, OUTPUT_FIELDS) into ring column
    ``slot`` (max, min, mean bit speed, stuck share), then the window's metrics over the
    ``filled`` newest columns into ``stats``."""
    rigs, n = rows.shape[0], rows.shape[1]
    periods = ring.shape[2]
    for k in range(rigs):
        err, total, stuck = 0.0, 0.0, 0.0
        hi, lo = -np.inf, np.inf
        for j in range(n):
            w = rows[k, j, _BIT]
            err += abs(w - setpoint[k])
            total += w
            stuck += rows[k, j, _STUCK]
            hi = max(hi, w)
            lo = min(lo, w)
        ring[0, k, slot] = hi
        ring[1, k, slot] = lo
        ring[2, k, slot] = total / n
        ring[3, k, slot] = stuck / n
        filled[k] = min(filled[k] + 1, periods)
        stats[k, S_ERROR] = err / n
        stats[k, S_PERIOD_MEAN] = total / n
        whi, wlo, wmean, wstuck = -np.inf, np.inf, 0.0, 0.0
        for i in range(filled[k]):
            c = (slot - i) % periods
            whi = max(whi, ring[0, k, c])
            wlo = min(wlo, ring[1, k, c])
            wmean += ring[2, k, c]
            wstuck += ring[3, k, c]
        wmean /= filled[k]
        stats[k, S_MEAN] = wmean
        stats[k, S_STUCK] = wstuck / filled[k]
        stats[k, S_SSI] = (whi - wlo) / (2.0 * wmean) if wmean > 0.0 else np.inf
