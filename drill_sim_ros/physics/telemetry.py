"""Downhole mud-pulse telemetry: frames of downhole values, their bits and latency (no ROS).

A downhole tool samples the bit's exact channels at ``telemetry.sample_hz`` (dividing
``rate_hz``) and summarises them over frame windows. The frame is a list of values, each
sent with a number of bits (``telemetry.frame``: ``name:bits,...``, the values of
:data:`drill_sim_ros.catalogue.FRAME_VALUES`, each a statistic of one exact field), plus
``telemetry.overhead_bits`` of synchronisation and parity. The bit budget
B = overhead + sum of the bits is sent at R = ``telemetry.bit_rate`` bit/s, back to back,
so the frame period is the transmission time rounded up to whole downhole samples,
T_f = ceil(B·f_s/R)/f_s. Frame k summarises the samples in [k·T_f, (k+1)·T_f); at the
window's end t_e the tool encodes it and sends it during [t_e, t_e + B/R]; the last bit
reaches the surface one pressure-wave travel time later:

    t_a = t_e + B/R + depth/c,

depth the bit depth at t_e and c the pressure wave speed in the mud, sqrt(K/rho) for a
rigid pipe (Wylie & Streeter 1993; about 1,200-1,500 m/s in water-based mud), or
``telemetry.wave_speed`` when given. The frame is decoded at the first downhole sample
time at or after t_a, and its ``frame_age`` is that time less t_e. With hydraulics, a frame
whose transmission meets a flow below ``telemetry.min_flow_rate`` (the pumps off) never
arrives.

**Encoding.** A value v on [lo, hi] with b bits is sent as the code
c = clamp(floor((v - lo)/(hi - lo)·(2^b - 1) + 1/2), 0, 2^b - 1) and decoded as
lo + c·(hi - lo)/(2^b - 1): a step of (hi - lo)/(2^b - 1), values beyond the range clip.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..catalogue import FRAME_VALUES, whole_steps
from ..paramspec import ParamSpec
from .errors import ConfigError

__all__ = ["TELEMETRY_PARAMETERS", "Frame", "MudPulse", "TelemetryParams", "decode",
           "encode", "parse_frame"]

#: The values a frame can carry by name. Speeds are the bit's (rad/s), wob the bit-rock
#: axial force (N), torque the bit-rock torque (N·m), ssi the stick-slip index of the bit
#: speed over the window (2, the top of its range, when the mean is not > 0).
VALUES = {v.name: v for v in FRAME_VALUES}
SSI_RANGE = 2.0
DEFAULT_FRAME = ",".join(f"{v.name}:{v.bits}" for v in FRAME_VALUES)
MAX_BITS = 32


def _p(*args: Any, **kw: Any) -> ParamSpec:
    return ParamSpec(*args, structural=True, scope="node", **kw)


TELEMETRY_PARAMETERS: tuple[ParamSpec, ...] = (
    _p("telemetry.bit_rate", "double", 2.0, "bit/s",
       "sensors: mud-pulse telemetry bit rate", 0.01, 1.0e5),
    _p("telemetry.frame", "string", DEFAULT_FRAME, "",
       "sensors: the frame's values and bits each, name:bits separated by commas"),
    _p("telemetry.overhead_bits", "integer", 12, "",
       "sensors: synchronisation and parity bits per frame", 0, 10000),
    _p("telemetry.sample_hz", "double", 100.0, "Hz",
       "sensors: the downhole tool's sample rate; must divide rate_hz", 1e-3, 100000.0),
    _p("telemetry.wave_speed", "double", 0.0, "m/s",
       "sensors: pressure wave speed in the mud (0 = sqrt(mud.bulk_modulus/mud.density))",
       0.0, 1.0e5),
    _p("telemetry.speed_max", "double", 150.0, "rad/s",
       "sensors: top of the frame's bit speed range (from 0)", 1e-3, 1e4),
    _p("telemetry.wob_max", "double", 5.0e5, "N",
       "sensors: top of the frame's WOB range (from 0)", 1.0, 1e8),
    _p("telemetry.torque_max", "double", 1.0e5, "N*m",
       "sensors: top of the frame's torque range (from 0)", 1.0, 1e8),
    _p("telemetry.min_flow_rate", "double", 1.0e-3, "m^3/s",
       "sensors, hydraulics: lowest flow that carries the pulses (below: pumps off, no "
       "telemetry)", 0.0, 10.0),
    _p("downhole_memory.rate_hz", "double", 50.0, "Hz",
       "sensors: rate of the downhole memory's exact bit channels (0 = none); must divide "
       "rate_hz", 0.0, 100000.0),
)


def parse_frame(text: str, axial: bool = True) -> tuple[tuple[str, int], ...]:
    """``name:bits,...`` -> ((name, bits), ...); ConfigError naming ``telemetry.frame``.
    Without axial dynamics the values that need them (``wob``) are left out."""
    out: list[tuple[str, int]] = []
    for item in text.split(","):
        name, sep, bits = item.strip().partition(":")
        if not sep or name not in VALUES:
            raise ConfigError("telemetry.frame", f"expected name:bits with a name among "
                                                 f"{', '.join(VALUES)}, got {item!r}")
        try:
            count = int(bits)
        except ValueError:
            count = 0
        if not 1 <= count <= MAX_BITS:
            raise ConfigError("telemetry.frame", f"{name}: bits must be an integer 1-{MAX_BITS}, "
                                                 f"got {bits!r}")
        if any(name == n for n, _ in out):
            raise ConfigError("telemetry.frame", f"{name} is listed twice")
        if VALUES[name].needs == "axial" and not axial:
            continue
        out.append((name, count))
    if not out:
        raise ConfigError("telemetry.frame", "no value this rig measures")
    return tuple(out)


def encode(value: float, high: float, bits: int, low: float = 0.0) -> int:
    """The code of ``value`` on [low, high] with ``bits`` bits (see the module)."""
    top = (1 << bits) - 1
    if value != value:
        return top
    code = math.floor((value - low) / (high - low) * top + 0.5)
    return min(max(code, 0), top)


def decode(code: int, high: float, bits: int, low: float = 0.0) -> float:
    """The value a code stands for."""
    return low + code * (high - low) / ((1 << bits) - 1)


@dataclass(frozen=True)
class TelemetryParams:
    """The validated telemetry parameters."""

    frame: tuple[tuple[str, int], ...]
    ranges: tuple[float, ...]  # the top of each frame value's range (the bottom is 0)
    fields: tuple[str, ...]  # the exact output fields the frame's values are statistics of
    bit_rate: float
    bits: int  # B, the frame's bit budget
    sample_hz: float
    stride: int  # physics steps per downhole sample
    samples_per_frame: int  # N = ceil(B f_s / R)
    wave_speed: float
    min_flow_rate: float

    @property
    def transmission_time(self) -> float:
        """B/R, s."""
        return self.bits / self.bit_rate

    @property
    def frame_period(self) -> float:
        """T_f, s."""
        return self.samples_per_frame / self.sample_hz

    @classmethod
    def from_values(cls, v: Mapping[str, Any], axial: bool) -> TelemetryParams:
        """From a rig's values; ConfigError naming the parameter."""
        frame = parse_frame(v["telemetry.frame"], axial)
        bits = v["telemetry.overhead_bits"] + sum(b for _, b in frame)
        rate, f_s = v["telemetry.bit_rate"], v["telemetry.sample_hz"]
        stride = whole_steps("telemetry.sample_hz", f_s, v["rate_hz"])
        wave = v["telemetry.wave_speed"]
        if wave == 0.0:
            if v["mud.density"] <= 0.0:
                raise ConfigError("telemetry.wave_speed", "must be > 0 with mud.density 0 "
                                                          "(no mud to carry the pulses)")
            wave = math.sqrt(v["mud.bulk_modulus"] / v["mud.density"])
        ranges = tuple(SSI_RANGE if VALUES[n].range is None else v[VALUES[n].range]
                       for n, _ in frame)
        fields = tuple(dict.fromkeys(VALUES[n].field for n, _ in frame))
        return cls(frame=frame, ranges=ranges, fields=fields, bit_rate=rate, bits=bits,
                   sample_hz=f_s,
                   stride=stride, samples_per_frame=max(1, math.ceil(bits * f_s / rate
                                                                     - 1e-9)),
                   wave_speed=wave, min_flow_rate=v["telemetry.min_flow_rate"])


@dataclass(frozen=True)
class Frame:
    """A decoded frame: its values (name -> SI value), the end of its window t_e (s) and
    the time it is decoded at the surface (s)."""

    values: dict[str, float]
    window_end: float
    arrival: float

    @property
    def age(self) -> float:
        """How old its newest measurement is when it is decoded, s."""
        return self.arrival - self.window_end


class MudPulse:
    """The downhole tool and the mud channel: ``sample`` once per downhole sample, in
    order, returns the frames decoded at that sample's time."""

    def __init__(self, params: TelemetryParams) -> None:
        self.params = params
        self._index = 0  # downhole samples taken
        self._reset_window()
        self._sending: tuple[float, float, dict[str, float]] | None = None  # (t_e, depth, values)
        self._lost = False
        self._flight: list[Frame] = []  # sent, not decoded yet
        self.sent = 0
        self.lost = 0

    def _reset_window(self) -> None:
        self._n = 0
        fields = self.params.fields
        self._sum = dict.fromkeys(fields, 0.0)
        self._lo = dict.fromkeys(fields, math.inf)
        self._hi = dict.fromkeys(fields, -math.inf)

    def _statistic(self, value: str) -> float:
        """A frame value's statistic over the window (see FrameValue)."""
        spec = VALUES[value]
        f = spec.field
        mean = self._sum[f] / self._n
        if spec.statistic == "mean":
            return mean
        if spec.statistic == "min":
            return self._lo[f]
        if spec.statistic == "max":
            return self._hi[f]
        return (self._hi[f] - self._lo[f]) / (2.0 * mean) if mean > 0.0 else SSI_RANGE

    def _summary(self) -> dict[str, float]:
        out = {}
        for (name, bits), high in zip(self.params.frame, self.params.ranges, strict=True):
            out[name] = decode(encode(self._statistic(name), high, bits), high, bits)
        return out

    def sample(self, t: float, channels: dict[str, float], flow: float,
               depth: float) -> list[Frame]:
        """One downhole sample at time ``t`` (s): ``channels`` the exact value of each of
        ``params.fields`` (SI), the pumps' flow (m³/s; inf without hydraulics), the bit
        depth (m)."""
        p = self.params
        if self._sending is not None:  # the frame on its way up
            t_e, d, values = self._sending
            if flow < p.min_flow_rate:
                self._lost = True
            if t >= t_e + p.transmission_time - 1e-9:
                self._sending = None
                if self._lost:
                    self.lost += 1
                else:
                    self.sent += 1
                    self._flight.append(Frame(values, t_e, t_e + p.transmission_time
                                              + d / p.wave_speed))
        if self._index and self._index % p.samples_per_frame == 0:  # a window ends at t
            self._sending = (t, depth, self._summary())
            self._lost = flow < p.min_flow_rate
            self._reset_window()
        self._index += 1
        self._n += 1
        total, lo, hi = self._sum, self._lo, self._hi
        for f in self.params.fields:
            x = channels[f]
            total[f] += x
            lo[f] = min(lo[f], x)
            hi[f] = max(hi[f], x)
        out = []
        while self._flight and self._flight[0].arrival <= t + 1e-9:
            f = self._flight.pop(0)
            out.append(Frame(f.values, f.window_end, t))
        return out
