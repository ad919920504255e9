"""The rig's instruments, its readings of itself: surface sensors, mud-pulse telemetry and
the downhole memory beside a running model (``sensors.enabled``; no ROS).

:class:`Instruments` runs the model in blocks whose rows fall on every sample instant of its
channels, feeds them the exact rows in order and queues the readings as messages
(topic, time, value):

- ``surface/<channel>``: the surface sensors (:mod:`drill_sim_ros.physics.sensors`), one per
  channel of :data:`drill_sim_ros.catalogue.SURFACE_CHANNELS` the rig has;
- ``downhole/<value>`` and ``downhole/frame_age`` (s): each telemetry frame when it is
  decoded at the surface (:mod:`drill_sim_ros.physics.telemetry`);
- ``downhole_memory/<channel>`` for each of
  :data:`drill_sim_ros.catalogue.MEMORY_CHANNELS` (the bit speed, rad/s, the bit-rock
  torque, N·m, and with axial dynamics the WOB, N): the exact bit channels at
  ``downhole_memory.rate_hz``, what a downhole dynamics sub stores for analysis after the
  run (recorded, never for a controller).

Every reading depends only on the step it belongs to and the seed, never on how the steps
were grouped into calls, so a lockstep rig, a real-time rig and ``drill-sim simulate`` give
the same readings.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import catalogue
from ..catalogue import whole_steps
from .coupled import HYDRAULIC_COLUMN
from .sensors import ChannelParams, SurfaceChannel
from .telemetry import MudPulse, TelemetryParams

__all__ = ["Instruments", "SensorParams", "instrument_topics"]


@dataclass(frozen=True)
class SensorParams:
    """The validated instruments of ``sensors.enabled: true``: the surface channels the rig
    has, the telemetry, and the memory's stride (0: no memory)."""

    seed: int
    channels: tuple[ChannelParams, ...]
    telemetry: TelemetryParams
    memory_stride: int
    axial: bool
    hydraulics: bool
    depth: float  # m, the bit's depth without axial dynamics (the string's length)

    @classmethod
    def from_values(cls, v: dict[str, Any]) -> SensorParams:
        """ConfigError naming the parameter."""
        axial, hydraulics = bool(v["axial.enabled"]), bool(v["hydraulics.enabled"])
        has = {"": True, "axial": axial, "hydraulics": hydraulics,
               "motor": bool(v["motor.enabled"])}
        channels = tuple(ChannelParams.from_values(v, c.name, i)
                         for i, c in enumerate(catalogue.SURFACE_CHANNELS) if has[c.needs])
        memory = v["downhole_memory.rate_hz"]
        stride = 0 if memory == 0.0 else whole_steps("downhole_memory.rate_hz", memory,
                                                     v["rate_hz"])
        return cls(seed=v["sensors.seed"], channels=channels,
                   telemetry=TelemetryParams.from_values(v, axial), memory_stride=stride,
                   axial=axial, hydraulics=hydraulics,
                   depth=v["string.length"] + v["string.collar_length"])

    @property
    def stride(self) -> int:
        """The greatest step count that every sample instant is a multiple of."""
        strides = [c.stride for c in self.channels] + [self.telemetry.stride]
        if self.memory_stride:
            strides.append(self.memory_stride)
        return math.gcd(*strides)

    def topics(self) -> tuple[str, ...]:
        """The Float64 topics (relative names) the instruments publish, in a fixed order."""
        out = [f"surface/{c.name}" for c in self.channels]
        out += [f"downhole/{name}" for name, _ in self.telemetry.frame]
        out.append("downhole/frame_age")
        if self.memory_stride:
            out += [f"downhole_memory/{c.name}" for c in self.memory()]
        return tuple(out)

    def memory(self) -> tuple[catalogue.MemoryChannel, ...]:
        """The downhole memory's channels on this rig (those it stores with a stride)."""
        return tuple(c for c in catalogue.MEMORY_CHANNELS if not c.needs or self.axial)


def instrument_topics(config: Any) -> tuple[str, ...]:
    """The instruments' topics of a configuration (empty with ``sensors.enabled: false``)."""
    return () if config.sensors is None else config.sensors.topics()


class Instruments:
    """The instruments of one run from t = 0. ``start(row)`` takes the outputs at t = 0;
    ``run(model, n, every)`` advances the model ``n`` steps and returns its rows at
    multiples of ``every`` steps (as ``RigModel.run``), feeding every row the channels
    need; ``take(until)`` pops the queued messages up to a time."""

    def __init__(self, config: Any) -> None:
        """``config``: a RigConfig with ``sensors.enabled: true``."""
        p = config.sensors
        if p is None:
            raise ValueError("sensors.enabled is false")
        self.params = p
        self.rate_hz = config.rate_hz
        col = HYDRAULIC_COLUMN  # the other rigs' columns are its first ones
        self._channels = [(SurfaceChannel(c, p.seed), c.stride, col[c.name],
                           f"surface/{c.name}") for c in p.channels]
        self.telemetry = MudPulse(p.telemetry)
        self._tel_stride = p.telemetry.stride
        self._tel_fields = [(f, col[f]) for f in p.telemetry.fields]
        self._tel_cols = (col["flow_rate"] if p.hydraulics else -1,
                          col["bit_depth"] if p.axial else -1)
        self._tel_topics = [(name, f"downhole/{name}") for name, _ in p.telemetry.frame]
        self._memory = [(col[c.field], f"downhole_memory/{c.name}") for c in p.memory()]
        self._mem_stride = p.memory_stride
        self.stride = p.stride
        self.topics = p.topics()
        self._queue: deque[tuple[float, str, float]] = deque()
        self._step = -1  # the last step fed

    def start(self, row: Iterable[float], step: int = 0) -> None:
        """The outputs at the first step (t = 0 unless a model already ran ``step``)."""
        self._feed(step, 1, [list(row)])

    def run(self, model: Any, n: int, every: int) -> np.ndarray:
        """``model.run(n, every=every)``, with the rows between fed to the channels."""
        s0 = model.step_count
        if s0 // self.stride == (s0 + n) // self.stride:  # no sample in these steps
            return model.run(n, every=every)
        g = math.gcd(every, self.stride)
        rows = model.run(n, every=g)
        if len(rows):
            first = (s0 // g + 1) * g
            self._feed(first, g, rows.tolist())
            if g != every:
                skip = (-(first // g)) % (every // g)
                rows = rows[skip::every // g]
        return rows

    def take(self, until: float = math.inf) -> list[tuple[float, str, float]]:
        """The queued messages (time s, topic, value) up to ``until`` s, in time order."""
        q = self._queue
        out = []
        while q and q[0][0] <= until:
            out.append(q.popleft())
        return out

    def _feed(self, step: int, g: int, rows: list[list[float]]) -> None:
        if step <= self._step:
            raise ValueError(f"step {step} fed twice (last fed {self._step})")
        put = self._queue.append
        channels, tel_stride, mem_stride = self._channels, self._tel_stride, self._mem_stride
        fl, dp = self._tel_cols
        tel_fields = self._tel_fields
        base = self.stride
        for row in rows:
            if step % base:  # no channel samples at this step
                step += g
                continue
            t = row[0]
            for channel, stride, column, topic in channels:
                if step % stride == 0:
                    value = channel.sample(row[column])
                    if value is not None:
                        put((t, topic, value))
            if step % tel_stride == 0:
                for frame in self.telemetry.sample(
                        t, {f: row[c] for f, c in tel_fields},
                        row[fl] if fl >= 0 else math.inf,
                        row[dp] if dp >= 0 else self.params.depth):
                    for name, topic in self._tel_topics:
                        put((t, topic, frame.values[name]))
                    put((t, "downhole/frame_age", frame.age))
            if mem_stride and step % mem_stride == 0:
                for column, topic in self._memory:
                    put((t, topic, row[column]))
            step += g
        self._step = step - g
