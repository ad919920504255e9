"""The auto-driller: a travelling-block speed command from WOB, ROP, surface torque and the
mud motor's differential pressure.

Pure Python, no ROS. ``AutoDriller.update(t, m)`` turns surface measurements
(``drill_sim_ros.control.Measurements``: ``wob`` or ``hook_load``, ``rop``,
``string_torque``, ``block_speed``, and ``standpipe_pressure`` for the fourth loop) into a
block speed command v (m/s, positive lowers the block, the rig's ``cmd_block_speed``),
beside the rotation laws of ``Controller``.

**Law.** Four PI loops each ask for a block speed (m/s):

- WOB:    u_W = K_W·(W_sp - W) + F_W,           W the weight on bit (N), K_W in (m/s)/N;
- ROP:    u_R = K_R·(ROP_max - ROP) + F_R,      ROP in m/s, K_R in (m/s)/(m/s);
- torque: u_T = K_T·(T_max - T) + F_T,          T the surface string torque (N·m),
  K_T in (m/s)/(N·m);
- ΔP:     u_P = K_P·(P_sp - P) + F_P,           P the motor's differential pressure (Pa),
  K_P in (m/s)/Pa; P_sp the smaller of ``delta_p_setpoint`` and ``delta_p_limit`` of
  those set (> 0). With neither set the loop is off: it never takes over and needs no
  pressure;

and the command is the smallest, clipped to [-v_max, v_max] (``block_speed_limit``: the
block neither lowers nor hoists faster), then slew-limited to ``block_acceleration_limit``
(m/s²). Whichever variable is closest to its limit thus sets the speed: the WOB (or ΔP)
setpoint while drilling, the ROP, torque or ΔP limit when it would be exceeded. Off bottom
W = 0, so the WOB loop asks for more than v_max and the block lowers at v_max until the bit
tags bottom; then WOB builds and the WOB loop slows the block to the rate the bit drills at.

**Differential pressure** as an auto-driller measures it: P = SPP - SPP_off, the standpipe
pressure less the off-bottom standpipe pressure SPP_off, the first SPP seen after engaging
(``reset``), recorded again by ``zero_off_bottom`` (the driller's button, pressed off bottom
with the pumps on).

**Anti-windup** (the standard pair for min-select override control). F_i (m/s) is each
loop's integral state. The selected loop integrates, dF/dt = K·e/T_i (T_i the
``autodriller.integral_time``, s), except while its ask is beyond the speed cap
(conditional integration). The loops not selected track the selected demand s through a
lag of time constant T_i (external reset feedback): F_i -> s, so u_i -> s + K_i·e_i, and a
loop takes over when its own variable passes its limit (e_i < 0), starting from the speed
in force; switching between loops is bumpless and no integral winds up while another loop
rules. (A loop that is off tracks too, so switching it on is bumpless.) While every loop
asks for more than the cap the selection stays where it is. The asks of the loops not
selected are back-calculated onto the speed range (F_i is moved so that u_i stays within
[-v_max, v_max]), and no state leaves [0, v_max]: off bottom all loops ask for more than
v_max and are held at it, so the WOB loop starts slowing the block as soon as WOB builds at
tagging, not once it has passed the setpoint; a loop far from its limit (K_i·e_i > 2 v_max,
e.g. the torque loop off bottom) stays above v_max whatever its variable does, instead of
taking over on the first swing of it (a torsional oscillation of the surface torque); and a
setpoint step that saturates the selected loop keeps its integral (the steady drilling
speed). The slew limit is the last stage, outside the loops: keep it well above the loops'
own rates (about v_max/T_c) so that it only shapes engagement and large steps. Off bottom
ROP is 0, so the ROP loop asks for F_R + K_R·``rop_limit``; with a ROP limit below
v_max/K_R it paces the approach.

**Filter.** Each loop's variable is low-passed (first order, ``autodriller.filter_time``
tau_f) before its error is formed, which keeps the loops off the string's axial modes.
The ΔP loop's error goes through a lead-lag (tau_h s + 1)/(tau_f s + 1) instead
(``autodriller.pressure_lead`` tau_h; 0 = the low-pass alone): the standpipe sees the
motor's pressure through the mud column's first-order lag of time constant tau_h, and the
lead undoes it, so that the standpipe's differential pressure follows its setpoint as the
other loops' variables follow theirs. On a setpoint step the motor's pressure leads the
standpipe's for a few seconds; the lead lifts the pressure's noise above 1/tau_f by
tau_h/tau_f, and needs tau_f > 0 (with tau_f = 0 the error passes unfiltered, without the
lead).

**Tuning.** ``drill_sim_ros.control.tuning`` derives the gains from the plant (IMC: T_i the
drill-off time (R_b + c_w)/k_eff, each loop a first-order lag of 5 s); ``autodriller.rig_file``
makes the controller use them for a rig parameter file (``Settings``). The defaults are that
rule's gains for ``config/drilling_vertical.yaml`` at its 12 rad/s: k_eff = 2.85e5 N/m,
R_b = 6.79e6 N·s/m, drill-off time 23.8 s, mu_T = 0.09 m, and a motor of
c_P = 415 Pa/(N·m) (0.0189 m³/rev at 80 %).

**WOB source.** ``wob_source: wob`` takes the rig's ``wob``; ``hook_load`` does what a
real auto-driller does: W = H_off - H with H the hook load (N) and H_off the off-bottom
hook load by the driller's rule (:class:`drill_sim_ros.surface_wob.SurfaceWob`: the mean
over ``surface_wob.ZERO_TIME`` s with the string rotating steadily and the block held
still), taken after engaging (``reset``) and again on ``zero_off_bottom``. While it is
being taken W is unknown, so the auto-driller holds the block: engage it (or ask for the
zero) off bottom, with the pumps at their drilling rate. Any missing measurement (NaN)
that an active loop needs makes the demand 0: the block decelerates to rest and resumes
when the measurements come back.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

from ..paramspec import ParamSpec
from ..surface_wob import SurfaceWob
from .laws import Measurements, RampLimiter

__all__ = ["AUTODRILLER_NAMES", "AUTODRILLER_PARAMETERS", "GAIN_NAMES", "HOIST_MODES", "LOOPS",
           "WOB_SOURCES", "AutoDriller", "Values"]

HOIST_MODES = ("none", "autodriller")
WOB_SOURCES = ("wob", "hook_load")
#: The override loops, in their tie-break order.
LOOPS = ("wob", "rop", "torque", "delta_p")


def _p(*args: Any, **kw: Any) -> ParamSpec:
    return ParamSpec(*args, scope="controller", **kw)


#: The auto-driller's parameters: the ``controller`` node's block channel, beside the
#: rotation ``mode`` (``CONTROLLER_PARAMETERS`` lists them after the rotation laws' ones).
AUTODRILLER_PARAMETERS: tuple[ParamSpec, ...] = (
    _p("hoist_mode", "string", "none", "",
       "block channel: none (nothing on cmd_block_speed) or autodriller",
       choices=HOIST_MODES),
    _p("wob_setpoint", "double", 100.0e3, "N",
       "autodriller: weight on bit setpoint W_sp", 0.0, 1.0e7),
    _p("wob_source", "string", "wob", "",
       "autodriller: WOB from the rig's wob or from hook_load (off-bottom hook "
       "load taken after engaging - hook load)", choices=WOB_SOURCES),
    _p("rop_limit", "double", 0.01, "m/s",
       "autodriller: rate of penetration limit (0.01 m/s = 36 m/h)", 1.0e-5, 0.1),
    _p("torque_limit_autodriller", "double", 25.0e3, "N*m",
       "autodriller: surface string torque limit", 1.0, 1.0e6),
    _p("block_speed_limit", "double", 0.02, "m/s",
       "autodriller: block speed cap, lowering and hoisting", 1.0e-4, 5.0),
    _p("block_acceleration_limit", "double", 0.01, "m/s^2",
       "autodriller: slew limit on the block speed command", 1.0e-4, 10.0),
    _p("delta_p_setpoint", "double", 0.0, "Pa",
       "autodriller: motor differential pressure setpoint (SPP - off-bottom SPP); "
       "0 = not set", 0.0, 1.0e8),
    _p("delta_p_limit", "double", 0.0, "Pa",
       "autodriller: motor differential pressure limit; 0 = not set (the loop holds "
       "the smaller of setpoint and limit set)", 0.0, 1.0e8),
    _p("autodriller.wob_kp", "double", 7.0e-7, "(m/s)/N",
       "autodriller: WOB loop gain K_W = tau_d/(R_b tau_c)", 1.0e-12, 1.0e-2),
    _p("autodriller.rop_kp", "double", 2.4, "",
       "autodriller: ROP loop gain K_R = tau_d/(2 tau_c), (m/s)/(m/s)", 1.0e-3, 1.0e3),
    _p("autodriller.torque_kp", "double", 5.2e-6, "(m/s)/(N*m)",
       "autodriller: torque loop gain K_T = K_W/(1.5 dT/dWOB)", 1.0e-12, 1.0),
    _p("autodriller.delta_p_kp", "double", 1.9e-8, "(m/s)/Pa",
       "autodriller: differential pressure loop gain K_P = K_T/(dP/dT)", 1.0e-15, 1.0e-2),
    _p("autodriller.integral_time", "double", 24.0, "s",
       "autodriller: integral (and tracking) time T_i of all four loops, the "
       "drill-off time tau_d", 0.1, 1.0e4),
    _p("autodriller.filter_time", "double", 1.25, "s",
       "autodriller: time constant tau_f of the first-order low-pass on each loop's "
       "measured variable, tau_c/4 (0 = unfiltered)", 0.0, 1.0e3),
    _p("autodriller.pressure_lead", "double", 0.0, "s",
       "autodriller: time constant tau_h of the lead on the differential pressure, "
       "the mud column's lag between the motor and the standpipe (0 = no lead)",
       0.0, 1.0e3),
    _p("autodriller.rig_file", "string", "", "",
       "autodriller: a rig parameter file; set, the four gains, T_i, tau_f and the "
       "pressure lead are derived from its plant at the rotation setpoint "
       "(control/tuning.py), replacing the values given"),
)
#: Their names: a change to one of them leaves the rotation law running.
AUTODRILLER_NAMES = frozenset(p.name for p in AUTODRILLER_PARAMETERS)
#: The parameters ``autodriller.rig_file`` derives.
GAIN_NAMES = (*(f"autodriller.{name}_kp" for name in LOOPS), "autodriller.integral_time",
              "autodriller.filter_time", "autodriller.pressure_lead")


class Values(Protocol):
    """What the auto-driller reads its parameters from: a value per parameter name (the
    controller's ``Settings``)."""

    def __getitem__(self, name: str) -> Any: ...


class AutoDriller:
    """Min-select of PI loops on WOB, ROP, surface torque and differential pressure -> block
    speed, m/s.

    ``settings`` are the controller's (``wob_setpoint``, ``rop_limit``,
    ``torque_limit_autodriller``, ``delta_p_setpoint``, ``delta_p_limit``,
    ``block_speed_limit``, ``block_acceleration_limit``, ``wob_source``, ``autodriller.*``),
    read at every update, so a new value takes effect without a restart. ``limiting`` names
    the loop that set the last command (``wob``, ``rop``, ``torque``, ``delta_p``; None
    before the first, or while a measurement is missing).
    """

    def __init__(self, settings: Values) -> None:
        self.settings = settings
        self._ramp = RampLimiter(settings["block_acceleration_limit"])
        self.reset()

    def reset(self) -> None:
        """Disengage: the next update engages afresh, from the measured block speed (0 if
        unknown), with the off-bottom hook load taken by the driller's rule and the
        off-bottom standpipe pressure from the next one seen."""
        self._t: float | None = None
        self.states = dict.fromkeys(LOOPS, 0.0)  # F_i, m/s
        self.demand = 0.0  # s, m/s: the selected demand after the speed limit
        self.limiting: str | None = None
        self._saturated = False  # the selected loop asked for more than the speed limit
        self.hook_zero = SurfaceWob()  # H_off, N
        self.off_bottom_pressure = math.nan  # Pa, SPP_off
        self.filtered = dict.fromkeys(LOOPS, math.nan)  # each loop's filtered variable
        self._pressure_error = math.nan  # Pa, the low-pass of the ΔP loop's raw error

    @property
    def off_bottom_hook_load(self) -> float:
        """H_off, N (NaN before the first zero)."""
        return self.hook_zero.zero

    def zero_off_bottom(self, m: Measurements) -> None:
        """The driller's button, pressed off bottom: take the standpipe pressure of ``m`` as
        the off-bottom one (the zero of the differential pressure) and the off-bottom hook
        load again by the driller's rule (with ``wob_source: hook_load`` the block is held
        while it is taken); a value not yet measured (NaN) keeps its zero. ValueError if
        neither is known."""
        if not (math.isfinite(m.hook_load) or math.isfinite(m.standpipe_pressure)):
            raise ValueError("no hook_load or standpipe_pressure measured yet")
        if math.isfinite(m.hook_load):
            self.hook_zero.request()
        if math.isfinite(m.standpipe_pressure):
            self.off_bottom_pressure = m.standpipe_pressure

    def delta_p_target(self) -> float | None:
        """P_sp, Pa: the smaller of ``delta_p_setpoint`` and ``delta_p_limit`` that are set
        (> 0); None with neither (the ΔP loop is off)."""
        s = self.settings
        given = [x for x in (s["delta_p_setpoint"], s["delta_p_limit"]) if x > 0.0]
        return min(given) if given else None

    def active(self) -> tuple[str, ...]:
        """The loops in the min-select: all four, or the first three with the ΔP loop off."""
        return LOOPS if self.delta_p_target() is not None else LOOPS[:3]

    def measured_wob(self, m: Measurements) -> float:
        """W, N, from the chosen ``wob_source`` (NaN while unknown or being zeroed)."""
        if self.settings["wob_source"] == "wob":
            return m.wob
        return math.nan if self.hook_zero.zeroing else self.hook_zero.wob(m.hook_load)

    def measured_delta_p(self, m: Measurements) -> float:
        """P = SPP - SPP_off, Pa (NaN while unknown)."""
        return m.standpipe_pressure - self.off_bottom_pressure

    def measured(self, m: Measurements) -> dict[str, float]:
        """Each loop's variable as measured: W (N), ROP (m/s), T (N·m), P (Pa)."""
        return {"wob": self.measured_wob(m), "rop": m.rop, "torque": m.string_torque,
                "delta_p": self.measured_delta_p(m)}

    def _filter(self, values: dict[str, float], h: float) -> dict[str, float]:
        """The first-order low-pass (``autodriller.filter_time`` tau_f) of each variable,
        exact for an input held over the interval h: y += (1 - exp(-h/tau_f))·(u - y).
        It starts at the first finite sample; a missing one (NaN) leaves it where it is."""
        tau = self.settings["autodriller.filter_time"]
        out = {}
        for name, u in values.items():
            y = self.filtered[name]
            if math.isfinite(u):
                if tau == 0.0 or not math.isfinite(y):
                    y = u
                else:
                    y += -math.expm1(-h / tau) * (u - y)
                self.filtered[name] = y
                out[name] = y
            else:
                out[name] = math.nan
        return out

    def _led(self, error: float, h: float) -> float:
        """The lead-lag (tau_h s + 1)/(tau_f s + 1) of the ΔP loop's raw error, Pa, by its
        partial fractions: e_f + (tau_h/tau_f)·(e - e_f), e_f the error's low-pass (as
        ``_filter``, from the first finite error; a missing one gives NaN)."""
        tau = self.settings["autodriller.filter_time"]
        if not math.isfinite(error) or tau == 0.0:
            return error
        low = self._pressure_error
        low = error if not math.isfinite(low) else low - math.expm1(-h / tau) * (error - low)
        self._pressure_error = low
        return low + self.settings["autodriller.pressure_lead"] / tau * (error - low)

    def errors(self, values: dict[str, float]) -> dict[str, float]:
        """Each active loop's error (limit or setpoint - ``values[name]``, the variable
        measured and filtered): N, m/s, N·m, Pa."""
        s = self.settings
        out = {"wob": s["wob_setpoint"] - values["wob"],
               "rop": s["rop_limit"] - values["rop"],
               "torque": s["torque_limit_autodriller"] - values["torque"]}
        target = self.delta_p_target()
        if target is not None:
            out["delta_p"] = target - values["delta_p"]
        return out

    def gains(self) -> dict[str, float]:
        """Each loop's proportional gain K_i: (m/s)/N, (m/s)/(m/s), (m/s)/(N·m), (m/s)/Pa."""
        s = self.settings
        return {name: s[f"autodriller.{name}_kp"] for name in LOOPS}

    def update(self, t: float, m: Measurements) -> float:
        """Block speed command at time ``t`` (s) from measurements ``m``, m/s."""
        s = self.settings
        if self._t is not None and t < self._t:
            self.reset()
        if self._t is None:
            start = m.block_speed if math.isfinite(m.block_speed) else 0.0
            self.states = dict.fromkeys(LOOPS, start)
            self.demand = start
            self._ramp.reset(start)
            h = 0.0
        else:
            h = t - self._t
        self._t = t
        # off bottom by the procedure; still: the block held at rest by the auto-driller
        self.hook_zero.sample(t, m.hook_load, off_bottom=True, speed=m.top_drive_speed,
                              block_speed=self._ramp.value)
        if math.isnan(self.off_bottom_pressure) and math.isfinite(m.standpipe_pressure):
            self.off_bottom_pressure = m.standpipe_pressure
        active = self.active()
        measured = self.measured(m)
        errors = self.errors(self._filter(measured, h))
        target = self.delta_p_target()
        if target is not None and self.settings["autodriller.pressure_lead"] > 0.0:
            errors["delta_p"] = self._led(target - measured["delta_p"], h)
        else:
            self._pressure_error = math.nan
        gains = self.gains()
        ti = s["autodriller.integral_time"]
        decay = math.exp(-h / ti)
        known = all(math.isfinite(e) for e in errors.values())
        for name in LOOPS:
            if known and name == self.limiting:
                if not self._saturated:  # conditional integration
                    self.states[name] += h * gains[name] * errors[name] / ti
            else:
                self.states[name] = self.demand + (self.states[name] - self.demand) * decay
        if known:
            limit = s["block_speed_limit"]
            asks = {name: gains[name] * errors[name] + self.states[name] for name in active}
            lowest = min(active, key=asks.__getitem__)
            if not (asks[lowest] > limit and self.limiting in asks
                    and asks[self.limiting] > limit):
                self.limiting = lowest  # else all ask for more than the cap: no switch
            for name, ask in asks.items():  # back-calculation onto [-limit, limit]
                state = self.states[name]
                if name != self.limiting:
                    state += min(max(ask, -limit), limit) - ask
                self.states[name] = min(max(state, 0.0), limit)
            ask = asks[self.limiting]
            self._saturated = abs(ask) > limit
            self.demand = min(max(ask, -limit), limit)
        else:
            self.limiting = None
            self.demand = 0.0
        self._ramp.rate = s["block_acceleration_limit"]
        return self._ramp.update(self.demand, h)
