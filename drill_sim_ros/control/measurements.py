"""What the controller reads: the rig's exact outputs or what a rig really has (no ROS).

The controller's ``measurements`` parameter chooses:

- ``exact``: the rig's exact topics (``string_torque``, ``top_drive_speed``,
  ``motor_torque``, ``hook_load``, ``wob``, ``rop``, ``block_speed``,
  ``standpipe_pressure``);
- ``surface``: only the rig's instruments (``sensors.enabled``): the surface sensors
  ``surface/string_torque``, ``surface/top_drive_speed``, ``surface/hook_load``,
  ``surface/standpipe_pressure``, the mud-pulse frames' ``downhole/wob`` (the auto-driller's
  WOB with ``wob_source: wob``, seconds old), and, from ``surface/block_position`` as rig
  software computes them, the block speed and the rate of penetration.

:class:`SurfaceEstimator` derives those two. The block speed is the slope of the block
position over the last ``surface.speed_window`` seconds,
v = (z(t) - z(t - T_w))/(t - t_first) over the samples in the window. The ROP is that
block speed while the bit is on bottom and 0 off bottom; on bottom means the surface WOB
is above ``surface.on_bottom_wob``. The surface WOB is the off-bottom hook load less the
hook load (:class:`drill_sim_ros.surface_wob.SurfaceWob`): the first hook load seen until
the driller's zero is taken, while the bit counts as off bottom. Start the controller
with the bit off bottom, as a driller zeroes the hook load there.

The topics are those of the catalogue's channels (:mod:`drill_sim_ros.catalogue`) that
name a measurement.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import fields
from typing import Any

from .. import catalogue
from ..paramspec import ParamSpec
from ..surface_wob import SurfaceWob
from .laws import Measurements

__all__ = ["MEASUREMENT_PARAMETERS", "MEASUREMENT_SOURCES", "SURFACE_TOPICS",
           "SurfaceEstimator", "topics_for"]

MEASUREMENT_SOURCES = ("exact", "surface")
#: ``surface``: the topic each measurement comes from, the surface channels' and the
#: telemetry frame's (block_speed and rop are derived from surface/block_position;
#: motor_torque has no surface channel).
SURFACE_TOPICS: dict[str, str] = {
    **{c.measurement: c.topic for c in catalogue.SURFACE_CHANNELS if c.measurement},
    **{v.measurement: f"downhole/{v.name}" for v in catalogue.FRAME_VALUES if v.measurement},
}
BLOCK_POSITION = "surface/block_position"


def _p(*args: Any, **kw: Any) -> ParamSpec:
    return ParamSpec(*args, scope="controller", **kw)


MEASUREMENT_PARAMETERS: tuple[ParamSpec, ...] = (
    _p("measurements", "string", "exact", "",
       "what the laws read: exact (the rig's exact topics) or surface (surface/* and "
       "downhole/* only, the rig's sensors.enabled instruments)",
       choices=MEASUREMENT_SOURCES),
    _p("surface.speed_window", "double", 1.0, "s",
       "surface: window of the block speed from surface/block_position", 0.01, 100.0),
    _p("surface.on_bottom_wob", "double", 10.0e3, "N",
       "surface: surface WOB above which the bit counts as on bottom (the ROP is the "
       "block speed there, 0 off bottom)", 0.0, 1.0e7),
)


def topics_for(measured: tuple[str, ...], source: str) -> dict[str, str]:
    """Topic -> measurement name of the measurements ``measured`` under ``source``
    (``surface``: block_speed and rop both come from surface/block_position)."""
    if source == "exact":
        return {name: name for name in measured}
    out = {SURFACE_TOPICS[name]: name for name in measured if name in SURFACE_TOPICS}
    if {"block_speed", "rop"} & set(measured):
        out[BLOCK_POSITION] = "block_position"
    return out


class SurfaceEstimator:
    """Measurements from the rig's instruments: ``on_message(topic, t, value)`` for each reading
    (t the time it is read, s), ``measurements()`` the latest, ``received[name]`` how many
    of each measurement arrived."""

    def __init__(self, speed_window: float = 1.0, on_bottom_wob: float = 10.0e3) -> None:
        self.speed_window = speed_window
        self.on_bottom_wob = on_bottom_wob
        self.values = {f.name: math.nan for f in fields(Measurements)}
        self.received = dict.fromkeys(self.values, 0)
        self._positions: deque[tuple[float, float]] = deque()
        self.hook_zero = SurfaceWob()

    def on_message(self, topic: str, t: float, value: float) -> None:
        """Take one reading of a surface/* or downhole/* topic (others are ignored)."""
        if topic == BLOCK_POSITION:
            self._on_position(t, value)
            return
        for name, source in SURFACE_TOPICS.items():
            if source == topic:
                self.values[name] = value
                self.received[name] += 1
                if name == "hook_load":
                    if math.isnan(self.hook_zero.zero):  # the string hangs off bottom
                        self.hook_zero.zero = value
                    self.hook_zero.sample(
                        t, value, off_bottom=not self.hook_zero.wob(value) > self.on_bottom_wob,
                        speed=self.values["top_drive_speed"],
                        block_speed=self.values["block_speed"])
                return

    def _on_position(self, t: float, z: float) -> None:
        q = self._positions
        q.append((t, z))
        while len(q) > 2 and q[1][0] <= t - self.speed_window:
            q.popleft()
        t0, z0 = q[0]
        speed = (z - z0) / (t - t0) if t > t0 else math.nan
        if math.isnan(speed):
            return
        wob = self.hook_zero.wob(self.values["hook_load"])
        on_bottom = wob > self.on_bottom_wob
        self.values["block_speed"] = speed
        self.values["rop"] = max(speed, 0.0) if on_bottom else 0.0
        self.received["block_speed"] += 1
        self.received["rop"] += 1

    def measurements(self) -> Measurements:
        """The latest of each measurement (NaN where none has arrived)."""
        return Measurements(**self.values)
