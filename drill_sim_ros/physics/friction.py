"""Bit friction: the Stribeck curve of eq. (5) and the static (stick) limit of eq. (4)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from .errors import ConfigError
from .exponential import exp


@njit(cache=True, _nrt=False, inline="always")
def stribeck_magnitude(speed: float, static: float, coulomb: float, ws: float,
                       sigma: float, flat: float) -> float:
    """|m_f| of eq. (5) at bit speed ``speed`` >= 0 (rad/s): M0 + (Ma - M0) e^{-(w/ws)^sigma}.

    ``flat`` is ``flat_ratio(Ma, M0)``: beyond it the sum is M0 to the last bit, so the
    exponential is not evaluated (pass ``math.inf`` to always evaluate it).

    >>> stribeck_magnitude(0.0, 57950.0, 37000.0, 1.0, 1.0, math.inf)  # Ma at rest
    57950.0
    >>> round(stribeck_magnitude(5.0, 57950.0, 37000.0, 1.0, 1.0, math.inf), 3)
    37141.16
    >>> stribeck_magnitude(50.0, 57950.0, 37000.0, 1.0, 1.0, flat_ratio(57950.0, 37000.0))
    37000.0
    """
    ratio = speed
    if ws != 1.0:  # r / 1.0 is r exactly and pow(r, 1.0) is r: skipping them is only faster
        ratio = speed / ws
    if sigma != 1.0:
        ratio = ratio ** sigma
    if ratio > flat:  # False for NaN: a non-finite speed still gives NaN
        return coulomb
    return coulomb + (static - coulomb) * exp(-ratio)


def flat_ratio(static: float, coulomb: float) -> float:
    """The (w/ws)^sigma beyond which M0 + (Ma - M0) e^{-(w/ws)^sigma} rounds to M0 exactly,
    so that ``stribeck_magnitude`` can skip the exponential without changing a bit.

    Rounding to nearest, M0 + p is M0 whenever |p| is below a quarter of M0's ulp (half the
    spacing of doubles on either side of M0, even just below a power of two). This returns
    the ratio where |Ma - M0| e^{-ratio} is an eighth of that ulp, a margin of 2 over the
    rounding of the log, the exp and the product. 0 if Ma = M0 (the term is 0); inf if M0 is
    0 or the bound is not finite (never skip). About 38 rad/s for Table 1's Ma and M0.

    >>> round(flat_ratio(57950.0, 37000.0), 2)
    37.68
    """
    d = abs(static - coulomb)
    if d == 0.0:
        return 0.0
    q = math.ulp(coulomb) / 8.0
    if not (q > 0.0 and math.isfinite(d) and math.isfinite(coulomb)):
        return math.inf
    return math.log(d / q)


@dataclass(frozen=True)
class FrictionParams:
    """Friction parameters; with ``bit_radius`` > 0 the torques come from weight on bit."""

    static_torque: float  # Ma, N·m
    coulomb_torque: float  # M0, N·m
    stribeck_speed: float  # ws, rad/s
    stribeck_exponent: float  # sigma
    bit_radius: float = 0.0  # R, m
    static_coefficient: float = 0.8  # mu_s
    coulomb_coefficient: float = 0.5  # mu_c
    wob: float = 0.0  # weight on bit, N

    def torques(self, wob: float | None = None) -> tuple[float, float]:
        """(Ma, M0) in N·m: given, or mu·R·WOB when ``bit_radius`` > 0.

        >>> FrictionParams(57950.0, 37000.0, 1.0, 1.0).torques()
        (57950.0, 37000.0)
        >>> FrictionParams(0.0, 0.0, 1.0, 1.0, bit_radius=0.125, wob=1e5).torques()
        (10000.0, 6250.0)
        """
        if self.bit_radius <= 0.0:
            return self.static_torque, self.coulomb_torque
        w = self.wob if wob is None else wob
        return (self.static_coefficient * self.bit_radius * w,
                self.coulomb_coefficient * self.bit_radius * w)

    def check(self) -> None:
        """Raise ConfigError unless Ma >= M0 >= 0 and ws > 0."""
        if self.stribeck_speed <= 0.0:
            raise ConfigError("friction.stribeck_speed", "must be > 0")
        if self.bit_radius > 0.0:
            if self.coulomb_coefficient > self.static_coefficient:
                raise ConfigError("friction.coulomb_coefficient",
                                  f"must not exceed friction.static_coefficient "
                                  f"({self.static_coefficient:g}), "
                                  f"got {self.coulomb_coefficient:g}")
        elif self.coulomb_torque > self.static_torque:
            raise ConfigError("friction.coulomb_torque",
                              f"must not exceed friction.static_torque "
                              f"({self.static_torque:g} N*m), got {self.coulomb_torque:g} N*m")
