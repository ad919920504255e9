"""The rig's diagnostics, free of ROS: what it reports, grouped and worded.

:data:`KEYS` is the one ordered table: each diagnostics status (``timing``, ``stick-slip``,
``commands``, ``drilling``) and the keys it carries, in the order they are published. :func:`values`
gathers those keys from the rig's bookkeeping (:mod:`drill_sim_ros.pacing`) and model;
:func:`statuses` turns them into :class:`Status` records (level, message, key/value text)
that the rig node copies into a ``diagnostic_msgs/DiagnosticArray``. Times in s, speeds in
rad/s, torques in N·m, forces in N.

>>> [name for name, _ in KEYS]
['timing', 'stick-slip', 'commands', 'drilling']
>>> text(True), text(0.5), text(float("nan"))
('true', '0.5', 'nan')
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .catalogue import COMMAND_TOPICS
from .pacing import LockstepGate, RejectCounter, StickSlipWindow

__all__ = ["ERROR", "KEYS", "OK", "WARN", "Status", "statuses", "text", "values"]

OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels

#: Timing keys that :meth:`drill_sim_ros.pacing.TimingStats.snapshot` provides.
TIMING_KEYS = ("achieved_real_time_factor", "window_s", "ticks", "overruns", "overruns_total",
               "skipped_publications", "skipped_publications_total", "worst_lateness_s",
               "worst_lateness_total_s", "tick_jitter_p99_s", "worst_tick_work_s")

#: Drilling keys (NaN without axial dynamics) and the output field behind each.
DRILLING = {"on_bottom": "on_bottom", "rop_m_s": "rop", "bit_wob_n": "wob",
            "hook_load_n": "hook_load", "bit_depth_m": "bit_depth", "hole_depth_m": "hole_depth",
            "block_speed_command_m_s": "block_speed"}
#: Hydraulic keys of the drilling status (NaN without hydraulics, the motor's without a
#: motor) and the output field behind each.
HYDRAULICS = {"flow_rate_m3_s": "flow_rate", "standpipe_pressure_pa": "standpipe_pressure",
              "differential_pressure_pa": "differential_pressure",
              "motor_speed_rad_s": "motor_speed"}
#: (status name, keys in publishing order) for every status the rig publishes.
KEYS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("timing", ("mode", "paused", "fault", "faults", "preparing", "sim_time_s", "steps",
                "real_time_factor",
                *TIMING_KEYS,
                "publish_rate_hz", "published", "pacing_thread_rt_priority",
                "lockstep_periods")),
    ("stick-slip", ("stuck", "bit_speed_rad_s", "stick_slip_index", "stick_fraction",
                    "ssi_window_s")),
    ("commands", ("speed_setpoint_rad_s", "torque_command_n_m", "wob_n",
                  "rejected_commands_total", *(f"rejected_{t}" for t in COMMAND_TOPICS),
                  "last_rejection")),
    ("drilling", (*DRILLING, "pumps_on", "flow_rate_command_m3_s", *HYDRAULICS,
                  "motor_stalled")),
)


def values(*, mode: str, paused: bool, fault: str, faults: int, sim_time: float, steps: int,
           real_time_factor: float,
           timing: Mapping[str, float], publish_rate_hz: float, published: int,
           rt_priority: int, stuck: bool, bit_speed: float, window: StickSlipWindow,
           speed_setpoint: float, torque_command: float, wob: float,
           rejects: RejectCounter, gate: LockstepGate,
           outputs: Mapping[str, float], flow_rate_command: float = math.nan,
           motor_stalled: bool | None = None, preparing: str = "") -> dict[str, Any]:
    """Every key of :data:`KEYS` from the rig's state (``mode``: ``lockstep``,
    ``real_time`` or ``as_fast_as_possible``; ``fault``: why stepping stopped, "" while it
    runs; ``faults``: how often it stopped; ``preparing``: the changes a reset waits for
    while their model is built and compiled off the executor, "" when none; ``timing``: a
    TimingStats snapshot; ``outputs``: the latest outputs by field name, for the drilling
    and hydraulic keys; ``flow_rate_command``: m³/s, NaN without hydraulics;
    ``motor_stalled``: None without a motor)."""
    flow = outputs.get("flow_rate", math.nan)
    out = {
        "mode": mode,
        "paused": paused,
        "fault": fault,
        "faults": faults,
        "preparing": preparing,
        "sim_time_s": sim_time,
        "steps": steps,
        "real_time_factor": real_time_factor,
        **{k: timing[k] for k in TIMING_KEYS},
        "publish_rate_hz": publish_rate_hz,
        "published": published,
        "pacing_thread_rt_priority": rt_priority,
        "lockstep_periods": gate.periods,
        "stuck": stuck,
        "bit_speed_rad_s": bit_speed,
        "stick_slip_index": window.ssi(),
        "stick_fraction": window.stick_fraction(),
        "ssi_window_s": window.window_s,
        "speed_setpoint_rad_s": speed_setpoint,
        "torque_command_n_m": torque_command,
        "wob_n": wob,
        "rejected_commands_total": rejects.total,
        **{f"rejected_{t}": rejects.counts.get(t, 0) for t in COMMAND_TOPICS},
        "last_rejection": rejects.last_reason,
        **{key: outputs.get(field, math.nan) for key, field in DRILLING.items()},
        "pumps_on": bool(flow > 0.0) if math.isfinite(flow) else math.nan,
        "flow_rate_command_m3_s": flow_rate_command,
        **{key: outputs.get(field, math.nan) for key, field in HYDRAULICS.items()},
        "motor_stalled": math.nan if motor_stalled is None else motor_stalled,
    }
    return {key: out[key] for _, keys in KEYS for key in keys}


@dataclass
class Status:
    """One diagnostics status: ``level`` OK/WARN/ERROR, a one-line ``message`` and the
    ``(key, text)`` pairs in :data:`KEYS` order."""

    name: str
    level: int
    message: str
    values: list[tuple[str, str]]


def _timing(d: Mapping[str, Any]) -> tuple[int, str]:
    if d["fault"]:
        return ERROR, f"stepping stopped: {d['fault']}"
    if d["preparing"]:
        return OK, f"preparing {d['preparing']} for the reset; stepping the current model"
    if d["paused"]:
        return OK, "paused"
    if d["mode"] == "real_time":
        late_ms = d["worst_lateness_s"] * 1e3
        return (WARN if d["overruns"] > 0 else OK,
                f"x{d['achieved_real_time_factor']:.3f} of real time, {int(d['overruns'])} "
                f"overruns, worst lateness {late_ms:.3f} ms")
    return OK, f"{d['mode']}: x{d['achieved_real_time_factor']:.1f} of real time"


def _stick_slip(d: Mapping[str, Any]) -> tuple[int, str]:
    ssi = d["stick_slip_index"]
    message = ("bit stuck" if d["stuck"] else "bit turning") + (
        f", SSI {ssi:.3f} over {d['ssi_window_s']:g} s" if math.isfinite(ssi) else "")
    return (WARN if d["stick_fraction"] > 0.0 else OK), message


def _commands(d: Mapping[str, Any]) -> tuple[int, str]:
    n = d["rejected_commands_total"]
    if not n:
        return OK, "0 rejected"
    return WARN, f"{n} rejected; last: {d['last_rejection']}"


def _drilling(d: Mapping[str, Any]) -> tuple[int, str]:
    if not math.isfinite(d["on_bottom"]):
        return OK, "no axial dynamics (axial.enabled false)"
    if d["on_bottom"] < 0.5:
        gap = d["hole_depth_m"] - d["bit_depth_m"]
        return _hydraulics(d, OK, f"off bottom, bit {gap:.2f} m above bottom")
    level, message = OK, (f"on bottom, ROP {d['rop_m_s'] * 3600.0:.1f} m/h, WOB "
                          f"{d['bit_wob_n'] / 1e3:.1f} kN")
    return _hydraulics(d, level, message)


def _hydraulics(d: Mapping[str, Any], level: int, message: str) -> tuple[int, str]:
    """The drilling status with hydraulics: the pumps and the motor (WARN stalled)."""
    if not math.isfinite(d["standpipe_pressure_pa"]):
        return level, message
    message += (f"; pumps on, {d['flow_rate_m3_s'] * 6e4:.0f} L/min, SPP "
                f"{d['standpipe_pressure_pa'] / 1e5:.1f} bar" if d["pumps_on"]
                else f"; pumps off, SPP {d['standpipe_pressure_pa'] / 1e5:.1f} bar")
    if d["motor_stalled"] is True:
        return WARN, message + f"; motor stalled, dP {d['differential_pressure_pa'] / 1e5:.1f} bar"
    if d["motor_stalled"] is False:
        message += f", motor dP {d['differential_pressure_pa'] / 1e5:.1f} bar"
    return level, message


_WORDING = {"timing": _timing, "stick-slip": _stick_slip, "commands": _commands,
            "drilling": _drilling}


def statuses(d: Mapping[str, Any], node_name: str) -> list[Status]:
    """The statuses of :data:`KEYS`, named ``NODE: group``, from :func:`values`' dict."""
    out = []
    for group, keys in KEYS:
        level, message = _WORDING[group](d)
        out.append(Status(f"{node_name}: {group}", level, message,
                          [(k, text(d[k])) for k in keys]))
    return out


def text(value: Any) -> str:
    """A diagnostics value as text: ``true``/``false``, floats by ``repr`` (``nan``, ``inf``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):  # numpy floats included
        value = float(value)
        return repr(value) if math.isfinite(value) else str(value)
    return str(value)
