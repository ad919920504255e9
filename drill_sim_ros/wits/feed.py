"""The WITS feed's state: the newest value of each rig channel, the surface WOB, the frames.

The feed keeps the newest sample of every channel it is given, from the rig's exact topics
(``take_exact``) and from the surface sensors' ``surface/<channel>`` topics
(``take_surface``), and builds record 01 frames from them (``frame``). Each item sends the
newest sample at the moment the frame is built: the specification's "(avg)" items are
whatever the sensor chain delivers (the surface sensors filter; the exact topics do not).

**Which channels.** ``source: exact`` sends the exact channels; ``surface`` the surface
ones (an item whose surface channel has no sample yet is left out); ``auto`` sends, for
each surface channel, the surface value while that topic has a publisher and a sample,
else the exact one. The surface channels are the catalogue's that fill a WITS item
(:data:`drill_sim_ros.catalogue.SURFACE_CHANNELS`). The depths (0108, 0110) and the ROP
(0113) come from the exact topics in every source: the sensors have no depth channels.

**Surface WOB (0116)** is what an auto-driller or a rig's display computes from the hook
load, by the same rule as ``control/autodriller.py`` with ``wob_source: hook_load``
(:class:`drill_sim_ros.surface_wob.SurfaceWob`): W = H_off - H, H the hook load and H_off
the off-bottom hook load, the mean hook load over ``surface_wob.ZERO_TIME`` s of frames
with the bit off bottom (bit depth < hole depth, from the depth topics), the top drive
rotating steadily, the block still (its position between frames) and, where the flow is
known, the pumps on at a steady rate. The surface zero averages every surface hook-load
sample given between the frames (``take_surface``), the exact one the frames' samples. The
zero is taken again each time the bit comes off bottom, and on ``request_zero``. Until a
zero is taken 0116 is left out.

>>> feed = Feed("metric", "exact")
>>> for name, value in {"bit_depth": 2928.0, "hole_depth": 2929.9, "hook_load": 9.0e5,
...                     "top_drive_speed": 12.0, "block_position": 30.0}.items():
...     feed.take_exact(name, value)
>>> for t in range(12):  # off bottom, rotating, the block still: the zero over 10 s
...     _ = feed.frame(float(t))
>>> feed.take_exact("bit_depth", 2929.95)
>>> feed.take_exact("hook_load", 8.4e5)
>>> feed.frame(12.0)
b'&&\\r\\n0105700101\\r\\n0106000012\\r\\n01082929.95\\r\\n01102929.90\\r\\n011230.00\\r\\n0114840.00\\r\\n011660.00\\r\\n0120114.59\\r\\n!!\\r\\n'
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from .. import catalogue
from ..paramspec import EXECUTOR, ConfigError, ParamSpec, validate
from ..surface_wob import SurfaceWob
from .record import DATE, ITEMS, TIME, UNIT_SETS, convert, date_time, format_frame

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "EXACT_CHANNELS", "SOURCES", "SURFACE_CHANNELS",
           "WITS_PARAMETERS", "Feed", "settings"]

SURFACE_WOB = "wob"  # the channel name of item 0116
#: The surface sensors' channels that fill an item, published on ``surface/<channel>``
#: when sensors are on.
SURFACE_CHANNELS = tuple(c.name for c in catalogue.SURFACE_CHANNELS if c.wits)
#: The rig's exact topics the feed reads: every item's channel.
EXACT_CHANNELS = tuple(item.channel for item in ITEMS
                       if item.channel and item.channel != SURFACE_WOB)
SOURCES = ("auto", "surface", "exact")
DEFAULT_HOST, DEFAULT_PORT = "127.0.0.1", 12345


def _p(name: str, kind: str, default, unit: str, text: str, low=None, high=None,
       choices: tuple[str, ...] = ()) -> ParamSpec:
    return ParamSpec(name, kind, default, unit, text, low, high, choices, read_only=True,
                     scope="node")


#: The ``wits`` node's parameters (all read once at start).
WITS_PARAMETERS: dict[str, ParamSpec] = {p.name: p for p in (
    _p("host", "string", DEFAULT_HOST, "",
       "address to listen on; any but a loopback address logs a warning (no authentication)"),
    _p("port", "integer", DEFAULT_PORT, "", "TCP port (0: any free port)", 0, 65535),
    _p("rate_hz", "double", 1.0, "Hz", "frames per second (wall time)", 0.01, 50.0),
    _p("units", "string", "metric", "", "unit set of the values (docs/wits.md)",
       choices=tuple(UNIT_SETS)),
    _p("source", "string", "auto", "",
       "channels sent: surface sensors, exact topics, or surface where published",
       choices=SOURCES),
    _p("max_clients", "integer", 32, "", "clients served at once; more are closed at once",
       1, 1024),
    _p("send_buffer_limit", "integer", 65536, "bytes",
       "queued bytes per client; a client that does not read loses its queued frames",
       256, 1_000_000_000),
    EXECUTOR,
)}


def settings(values: dict) -> dict:
    """All the node's parameters from the ``values`` given (the rest default), checked:
    ConfigError naming the first bad or unknown one."""
    out = {name: spec.default for name, spec in WITS_PARAMETERS.items()}
    out.update(validate(WITS_PARAMETERS, values))
    out["host"] = out["host"].strip()
    if not out["host"]:
        raise ConfigError("host", "must be an address or a host name, got an empty string")
    return out


class Feed:
    """The newest values and the record 01 frames built from them (see the module text)."""

    def __init__(self, units: str = "metric", source: str = "auto") -> None:
        if units not in UNIT_SETS:
            raise ConfigError("units", f"must be one of {', '.join(UNIT_SETS)}, got {units!r}")
        if source not in SOURCES:
            raise ConfigError("source", f"must be one of {', '.join(SOURCES)}, got {source!r}")
        self.units = units
        self.source = source
        self.exact: dict[str, float] = {}
        self.surface: dict[str, float] = {}
        self.hook_zero = {"exact": SurfaceWob(), "surface": SurfaceWob()}  # H_off of each
        self._hook_loads: list[float] = []  # surface hook loads since the last frame
        self._block = {"exact": (math.nan, math.nan), "surface": (math.nan, math.nan)}
        self._was_off_bottom = True
        self.frames = 0

    def take_exact(self, channel: str, value: float) -> None:
        """A sample of the exact topic ``channel`` (SI)."""
        self.exact[channel] = value

    def take_surface(self, channel: str, value: float) -> None:
        """A sample of ``surface/<channel>`` (SI); give every hook-load sample, in order,
        for the surface WOB's zero."""
        self.surface[channel] = value
        if channel == "hook_load":
            self._hook_loads.append(value)

    def off_bottom(self) -> bool:
        """The bit is above the hole bottom (False while a depth is unknown)."""
        bit, hole = self.exact.get("bit_depth", math.nan), self.exact.get("hole_depth", math.nan)
        return bit < hole

    def request_zero(self) -> None:
        """Take both off-bottom hook loads again (from the next frames that qualify)."""
        for zero in self.hook_zero.values():
            zero.request()

    def zero_off_bottom(self, t: float) -> None:
        """Feed the hook loads since the last frame, and the conditions at clock time ``t``
        (s), to each source's zero (the frame does); the bit coming off bottom requests a
        new zero."""
        off = self.off_bottom()
        if off and not self._was_off_bottom:
            self.request_zero()
        self._was_off_bottom = off
        for source, values in (("exact", self.exact), ("surface", self.surface)):
            def value(name: str, values: dict[str, float] = values) -> float:
                return values.get(name, self.exact.get(name, math.nan))
            z, (t0, z0) = value("block_position"), self._block[source]
            self._block[source] = (t, z)
            block_speed = (z - z0) / (t - t0) if t > t0 else math.nan
            flow = value("flow_rate")
            samples = (self._hook_loads if source == "surface"
                       else [self.exact.get("hook_load", math.nan)])
            for hook_load in samples:
                self.hook_zero[source].sample(
                    t, hook_load, off_bottom=off, speed=value("top_drive_speed"),
                    block_speed=block_speed, flow=flow if math.isfinite(flow) else None)
        self._hook_loads = []

    def uses_surface(self, channel: str, live: Iterable[str] = ()) -> bool:
        """Whether ``channel`` is sent from its surface topic; ``live``: the surface
        channels whose topics have a publisher (``auto`` only)."""
        if channel not in SURFACE_CHANNELS or self.source == "exact":
            return False
        if self.source == "surface":
            return True
        return channel in live and channel in self.surface

    def values(self, live: Iterable[str] = ()) -> dict[str, float]:
        """Each item's channel -> its SI value (NaN when unknown), surface WOB included."""
        live = frozenset(live)
        out = {}
        for item in ITEMS:
            if not item.channel or item.channel == SURFACE_WOB:
                continue
            channels = self.surface if self.uses_surface(item.channel, live) else self.exact
            out[item.channel] = channels.get(item.channel, math.nan)
        hook = "surface" if self.uses_surface("hook_load", live) else "exact"
        out[SURFACE_WOB] = self.hook_zero[hook].wob(out["hook_load"])
        return out

    def lines(self, t: float, live: Iterable[str] = ()) -> list[tuple[str, str]]:
        """The (code, value text) pairs of a frame at clock time ``t`` (s since the epoch
        of the ROS clock); items with no value are left out."""
        date, time = date_time(t)
        values = self.values(live)
        out = []
        for item in ITEMS:
            if item.code == DATE:
                out.append((DATE, date))
            elif item.code == TIME:
                out.append((TIME, time))
            else:
                text = convert(values[item.channel], item.quantity, self.units)
                if text is not None:
                    out.append((item.code, text))
        return out

    def frame(self, t: float, live: Iterable[str] = ()) -> bytes:
        """One record 01 frame at clock time ``t``, as bytes to send (the surface WOB's
        zeros take their samples first)."""
        self.frames += 1
        self.zero_off_bottom(t)
        return format_frame(self.lines(t, live))
