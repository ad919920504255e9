"""Surface sensors: what the rig's surface sensors make of the model's exact outputs (no ROS).

Each surface channel of :data:`drill_sim_ros.catalogue.SURFACE_CHANNELS` (hook load, string
torque, top-drive speed, block position, and with hydraulics the standpipe pressure and the
pumps' flow) samples its exact output at its own
rate ``f = sensors.<channel>.rate_hz`` (dividing the physics ``rate_hz``, so every sample
falls on a step), at t_j = j/f, and turns the value x_j into a reading in four stages:

1. **filter**, a first-order low-pass of time constant tau (the transducer and its
   anti-alias filter), exact for an input held over the sample period T = 1/f:
   y_j = y_{j-1} + (1 - exp(-T/tau))·(x_j - y_{j-1}), y_0 = x_0 (tau = 0: y_j = x_j);
2. **noise**, y_j + sigma·n_j, n_j standard normal from the channel's own generator
   (numpy PCG64 seeded from ``sensors.seed`` and the channel's index), drawn one per
   sample in sample order, so the readings do not depend on how the steps were grouped;
3. **quantisation** to the resolution q: q·floor(v/q + 1/2) (q = 0: none);
4. **delay** of D = floor(delay·f + 1/2) whole sample periods (the nearest, halves up):
   the reading published at t_j is the one of sample j - D (nothing before t_D).

:class:`SurfaceChannel` is one channel; :mod:`drill_sim_ros.physics.instruments` runs them
beside the model. The parameter table is :data:`SENSOR_PARAMETERS` (in the model's table).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import catalogue
from ..catalogue import Channel, whole_steps
from ..paramspec import ParamSpec

__all__ = ["SENSOR_PARAMETERS", "ChannelParams", "NoiseSource", "SurfaceChannel",
           "filter_gain", "quantize"]

#: Normal draws a channel's generator makes at a time (any fixed size keeps the sequence).
NOISE_BLOCK = 256


def _channel_specs(channel: Channel) -> tuple[ParamSpec, ...]:
    name, unit = channel.name, channel.unit
    noise, resolution, rate = channel.noise, channel.resolution, channel.rate_hz
    delay, tau = channel.delay, channel.filter
    p = f"sensors.{name}"
    return (
        ParamSpec(f"{p}.noise", "double", noise, unit,
                  f"sensors: {name} noise standard deviation", 0.0, 1e12, structural=True,
                  scope="node"),
        ParamSpec(f"{p}.resolution", "double", resolution, unit,
                  f"sensors: {name} quantisation step (0 = none)", 0.0, 1e12,
                  structural=True, scope="node"),
        ParamSpec(f"{p}.rate_hz", "double", rate, "Hz",
                  f"sensors: {name} sample rate; must divide rate_hz", 1e-3, 100000.0,
                  structural=True, scope="node"),
        ParamSpec(f"{p}.delay", "double", delay, "s",
                  f"sensors: {name} delay (whole sample periods)", 0.0, 3600.0,
                  structural=True, scope="node"),
        ParamSpec(f"{p}.filter", "double", tau, "s",
                  f"sensors: {name} first-order low-pass time constant (0 = none)", 0.0,
                  3600.0, structural=True, scope="node"),
    )


SENSOR_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("sensors.enabled", "bool", False, "",
              "the rig's instruments: surface sensors, mud-pulse telemetry and the downhole memory "
              "on surface/*, downhole/* and downhole_memory/*", structural=True,
              read_only=True, scope="node"),
    ParamSpec("sensors.seed", "integer", 0, "", "sensors: seed of every noise generator",
              0, 2**31 - 1, structural=True, scope="node"),
    *(spec for channel in catalogue.SURFACE_CHANNELS for spec in _channel_specs(channel)),
)


def filter_gain(period: float, tau: float) -> float:
    """1 - exp(-T/tau): the low-pass's gain per sample (1 with tau = 0)."""
    return 1.0 if tau == 0.0 else -math.expm1(-period / tau)


def quantize(value: float, resolution: float) -> float:
    """``value`` rounded to the nearest multiple of ``resolution`` (halves up); 0: as is."""
    if resolution == 0.0:
        return value
    return resolution * math.floor(value / resolution + 0.5)


@dataclass(frozen=True)
class ChannelParams:
    """One surface channel's validated parameters (SI)."""

    name: str
    index: int
    noise: float
    resolution: float
    rate_hz: float
    delay: float
    filter: float
    stride: int  # physics steps per sample
    delay_samples: int

    @classmethod
    def from_values(cls, v: Mapping[str, Any], name: str, index: int) -> ChannelParams:
        """The channel ``name``'s parameters from a rig's values (ConfigError naming one)."""
        p = f"sensors.{name}"
        rate = v[f"{p}.rate_hz"]
        stride = whole_steps(f"{p}.rate_hz", rate, v["rate_hz"])
        return cls(name=name, index=index, noise=v[f"{p}.noise"],
                   resolution=v[f"{p}.resolution"], rate_hz=rate, delay=v[f"{p}.delay"],
                   filter=v[f"{p}.filter"], stride=stride,
                   delay_samples=math.floor(v[f"{p}.delay"] * rate + 0.5))


class NoiseSource:
    """Standard normal numbers from a seeded PCG64, one per call, in a fixed order."""

    def __init__(self, seed: int, stream: int) -> None:
        self._rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, stream])))
        self._block: list[float] = []
        self._next = 0

    def draw(self) -> float:
        """The next number."""
        if self._next == len(self._block):
            self._block = self._rng.standard_normal(NOISE_BLOCK).tolist()
            self._next = 0
        value = self._block[self._next]
        self._next += 1
        return value


class SurfaceChannel:
    """One surface sensor: ``sample(x)`` takes the exact value of its next sample and
    returns the reading due at that sample's time (None while the delay line fills)."""

    def __init__(self, params: ChannelParams, seed: int) -> None:
        self.params = params
        self._gain = filter_gain(1.0 / params.rate_hz, params.filter)
        self._noise = NoiseSource(seed, params.index) if params.noise > 0.0 else None
        self._line: deque[float] = deque()
        self._y = math.nan

    def sample(self, x: float) -> float | None:
        """Filter, noise, quantisation and delay of one sample (see the module)."""
        p = self.params
        y = self._y
        y = x if y != y else y + self._gain * (x - y)  # the first sample starts the filter
        self._y = y
        if self._noise is not None:
            y += p.noise * self._noise.draw()
        y = quantize(y, p.resolution)
        if p.delay_samples == 0:
            return y
        self._line.append(y)
        if len(self._line) > p.delay_samples:
            return self._line.popleft()
        return None
