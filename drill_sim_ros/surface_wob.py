"""Weight on bit from the hook load, with the driller's zero (no ROS, no imports of the
package: the auto-driller, the controller's measurements, the WITS feed and the
AutoDriller environment all use it).

The surface WOB is W = H_off - H, H the hook load (N) and H_off the off-bottom hook load:
the hook load with the string as it drills (rotating, the pumps on) but the bit off
bottom. The driller's rule for H_off (the "zero" or "tare" of the weight indicator and of
an auto-driller): pick the bit up off bottom, bring the string to its set speed and the
pumps to their drilling rate, hold the block still, and take the mean hook load over a
stated time (:data:`ZERO_TIME`); take it again on request (after a connection, a change of
flow or speed). Rotating and circulating while zeroing puts the string's drag and the
hydraulic forces into the zero as they are while drilling, so that W is the bit's load
alone; averaging removes the sensor's noise and the string's axial oscillation.

:class:`SurfaceWob` applies it to a stream of samples. A sample counts towards the zero
while :func:`ready` holds: the bit off bottom (the caller's knowledge: the depths, or the
procedure of engaging off bottom), the top-drive speed above :data:`MIN_SPEED` and within
:data:`STEADY_TOLERANCE` of its mean over the window (the drive holding its set speed),
the block speed within :data:`BLOCK_TOLERANCE` of 0, and, with pumps, the flow above 0 and
within the same tolerance of its mean. A sample that breaks a condition starts the window
afresh. Once a window spans ``zero_time`` seconds, H_off is its mean hook load; until a
first zero W is NaN (unknown) or uses a provisional zero given; after a request the old
zero holds until the new one is taken.

>>> w = SurfaceWob(zero_time=3.0)
>>> for t in range(4):  # four samples over 3 s, 1 kN either side of 900 kN
...     w.sample(float(t), 9.0e5 + 1e3 * (-1) ** t, off_bottom=True, speed=12.0,
...              block_speed=0.0)
>>> w.zero, w.wob(8.4e5)
(900000.0, 60000.0)
"""

from __future__ import annotations

import math

__all__ = ["BLOCK_TOLERANCE", "MIN_SPEED", "STEADY_TOLERANCE", "ZERO_TIME", "SurfaceWob"]

ZERO_TIME = 10.0  # s, the hook load is averaged over this long
MIN_SPEED = 0.5  # rad/s, below: the string is not rotating
STEADY_TOLERANCE = 0.05  # of the window's mean: the speed and the flow are held
BLOCK_TOLERANCE = 5.0e-3  # m/s, the block is still (a surface block speed's noise is ~1 mm/s)


class SurfaceWob:
    """The surface WOB W = H_off - H with H_off taken by the driller's rule (see the
    module). ``sample`` once per hook-load sample; ``request`` to take the zero again."""

    def __init__(self, zero_time: float = ZERO_TIME, zero: float = math.nan) -> None:
        """``zero``: a provisional H_off (N) until the first is taken (NaN: none)."""
        self.zero_time = zero_time
        self.zero = zero  # N, H_off
        self.zeroing = True  # a zero is wanted
        self._restart()

    def _restart(self) -> None:
        self._t0 = math.nan
        self._n = 0
        self._sum = self._speed = self._flow = 0.0

    def request(self) -> None:
        """Take the zero again from the next samples that meet the conditions (the current
        one holds until then)."""
        self.zeroing = True
        self._restart()

    def ready(self, off_bottom: bool, speed: float, block_speed: float,
              flow: float | None = None) -> bool:
        """Whether a sample with these conditions may join the window: the bit off bottom,
        the top-drive speed (rad/s) steady above MIN_SPEED, the block speed (m/s) within
        BLOCK_TOLERANCE of 0, and the flow (m³/s; None: no pumps) steady above 0."""
        if not (off_bottom and speed > MIN_SPEED and abs(block_speed) <= BLOCK_TOLERANCE):
            return False
        if flow is not None and not flow > 0.0:
            return False
        if self._n == 0:
            return True
        n = self._n
        held = abs(speed - self._speed / n) <= STEADY_TOLERANCE * self._speed / n
        return held and (flow is None or abs(flow - self._flow / n)
                         <= STEADY_TOLERANCE * self._flow / n)

    def sample(self, t: float, hook_load: float, *, off_bottom: bool, speed: float,
               block_speed: float, flow: float | None = None) -> None:
        """One hook-load sample (N) at time ``t`` (s) with the conditions at that time (see
        ``ready``); NaN values break the window. A sample off the window's mean speed or
        flow starts a new window."""
        if not self.zeroing:
            return
        fits = math.isfinite(hook_load) and self.ready(off_bottom, speed, block_speed, flow)
        if not fits and self._n:
            self._restart()
            fits = math.isfinite(hook_load) and self.ready(off_bottom, speed, block_speed, flow)
        if not fits:
            return
        if self._n == 0:
            self._t0 = t
        self._n += 1
        self._sum += hook_load
        self._speed += speed
        self._flow += 0.0 if flow is None else flow
        if t - self._t0 >= self.zero_time - 1e-9:
            self.zero = self._sum / self._n
            self.zeroing = False
            self._restart()

    def wob(self, hook_load: float) -> float:
        """W = H_off - H, N (NaN before the first zero)."""
        return self.zero - hook_load
