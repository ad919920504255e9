"""The top drive: an ideal speed source (the paper's case), a PI speed loop, or a torque source."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ConfigError

DRIVE_MODES = ("ideal_speed", "pi_speed", "torque")
IDEAL_SPEED, PI_SPEED, TORQUE = range(3)


@dataclass(frozen=True)
class DriveParams:
    """``pi_speed``: M = clip(kp (w_sp - w) + ki ∫(w_sp - w) dt, ±torque_limit), N·m, with
    conditional-integration anti-windup (the integral holds while the output is saturated
    and the error would drive it further). Leaving saturation is not located inside a step
    (unlike stick and slip), so the PI drive is first-order accurate around those instants."""

    mode: str
    kp: float  # N·m·s/rad
    ki: float  # N·m/rad
    torque_limit: float  # N·m
    max_speed: float  # rad/s

    @property
    def code(self) -> int:
        """The integrator's mode number."""
        return DRIVE_MODES.index(self.mode)

    def check_speed(self, name: str, value: float) -> None:
        """Reject a speed setpoint beyond ``max_speed``."""
        if abs(value) > self.max_speed:
            raise ConfigError(name, f"|{value:g}| rad/s exceeds drive.max_speed "
                                    f"({self.max_speed:g} rad/s)")

    def check_torque(self, name: str, value: float) -> None:
        """Reject a torque command beyond ``torque_limit``."""
        if abs(value) > self.torque_limit:
            raise ConfigError(name, f"|{value:g}| N*m exceeds drive.torque_limit "
                                    f"({self.torque_limit:g} N*m)")
