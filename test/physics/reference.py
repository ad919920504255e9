"""Event-driven reference solver for the torsional stick-slip chain (test helper).

This module is the independent yardstick the package's fixed-step integrator is
measured against. It deliberately imports nothing from ``drill_sim_ros``: the
model equations are written out again here from the paper (eqs. (4)-(6)) and its
N-element, WOB and top-drive generalisations, and integrated in a completely different way.

Model
-----
N+1 inertias, index 0 = top drive, index N = bit; angles ``phi_i``, speeds
``w_i``. Spring/damper element i (i = 0..N-1) joins inertias i and i+1 and
carries the torque::

    tau_i = k_i (phi_i - phi_{i+1}) + c_i (w_i - w_{i+1})

Every inertia has a ground (absolute) damper g_i::

    J_i dw_i/dt = tau_{i-1} - tau_i - g_i w_i   (+ M on i = 0)  (- m_f on i = N)

Bit friction, eq. (5) with Stribeck exponent sigma, in slip::

    m_f(w) = [M0 + (Ma - M0) exp(-|w/ws|^sigma)] sgn(w)

Stick logic, eq. (4): while w_N = 0 the bit stays stuck as long as
``|T_ext| < Ma`` where ``T_ext = tau_{N-1}`` evaluated with ``w_N = 0`` (the
torque the string applies to the bit); the friction then equals ``T_ext`` and
the bit angle is frozen. It breaks loose when ``|T_ext|`` reaches ``Ma`` and
slips in the direction ``sgn(T_ext)``. A slip ends when ``w_N`` returns to 0;
the bit then sticks if ``|T_ext| < Ma`` and otherwise slips the other way.

Top drive modes: ``ideal_speed`` (w_0 held at the setpoint from t = 0, so
phi_0 = phi_0(0) + w_sp t), ``torque`` (constant motor torque M on a free
inertia) and ``pi_speed`` (M = clip(kp e + ki int e dt, +-torque_limit),
e = w_sp - w_0, no anti-windup).

Method
------
The trajectory is split into segments in which the right-hand side is smooth:

* slip segment: the friction sign s is fixed for the whole segment (so
  ``|w_N|`` is replaced by ``s w_N`` and no ``sgn`` is evaluated) and a
  terminal, direction-aware event ``s w_N = 0`` ends it;
* stick segment: the bit's speed and angle are frozen (their derivatives are
  identically zero, ``w_N`` is exactly 0.0) and terminal events
  ``T_ext = +Ma`` / ``T_ext = -Ma`` end it;
* for ``pi_speed`` the motor-torque saturation switches are further events,
  and with ``anti_windup`` so are the switches of the integrator freeze
  (conditional integration: the integral holds while the raw PI output is
  beyond the limit and the speed error would push it further out).

Each segment is integrated by ``scipy.integrate.solve_ivp`` (DOP853 by
default) at tight tolerances, event times are found by the solver's root
finder on the dense output, the state is patched exactly at the switch (w_N
set to 0.0 at a stop) and the next segment is started with the new mode. The
piecewise dense output is kept, so the solution can be evaluated at any time
(:meth:`ReferenceResult.evaluate`), and is sampled on the requested grid.
Local bit-speed extrema are recorded as non-terminal events, which gives the
peak bit speed without sampling error.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

DRIVE_MODES = ("ideal_speed", "torque", "pi_speed")

STICK = "stick"
SLIP = "slip"


@dataclass(frozen=True)
class Event:
    """A mode switch (or a recorded extremum) of the reference trajectory.

    kind is one of ``"break_loose"`` (stick -> slip), ``"stick"`` (slip ends and
    the bit sticks), ``"reversal"`` (slip ends and the bit slips the other way),
    ``"saturation"`` / ``"desaturation"`` (pi_speed motor-torque limit),
    ``"freeze"`` / ``"unfreeze"`` (pi_speed anti-windup integrator hold),
    ``"peak"`` (local extremum of the bit speed inside a slip; ``value`` holds
    the bit speed). ``direction`` is the slip direction after the event (0 when
    stuck) and, for ``"peak"``, the slip direction it occurred in.
    """

    time: float
    kind: str
    direction: int = 0
    value: float = float("nan")


@dataclass
class _Segment:
    t0: float
    t1: float
    mode: str  # STICK or SLIP
    sign: int  # slip direction (0 when stuck)
    sat: int  # pi_speed saturation state: -1, 0, +1 (0 for other drives)
    frozen: bool  # pi_speed anti-windup: integral held
    sol: object  # scipy OdeSolution
    y0: np.ndarray
    frozen_bit: tuple[float, float] | None = None  # (phi_N, 0.0) while stuck


@dataclass
class ReferenceResult:
    """Sampled reference trajectory plus the exact event list.

    Arrays are sampled at ``t`` (shape (n,)); ``phi`` and ``w`` have shape
    (n, N+1) with column 0 the top drive and column -1 the bit.
    ``string_torque`` is tau_0 (spring + relative damper at the surface),
    ``bit_external_torque`` is tau_{N-1} (what the string applies to the bit),
    ``friction_torque`` is m_f (equal to tau_{N-1} while stuck),
    ``bit_torque`` is the net torque J_N dw_N/dt (eq. (8)'s Delta m; 0 while
    stuck), ``motor_torque`` the torque the drive applies (for ideal_speed the
    torque that holds w_0 at the setpoint: tau_0 + g_0 w_sp).
    """

    t: np.ndarray
    phi: np.ndarray
    w: np.ndarray
    string_torque: np.ndarray
    bit_external_torque: np.ndarray
    friction_torque: np.ndarray
    bit_torque: np.ndarray
    motor_torque: np.ndarray
    stuck: np.ndarray
    events: list[Event]
    segments: list[_Segment] = field(repr=False)
    _model: _Model = field(repr=False)

    @property
    def bit_speed(self) -> np.ndarray:
        return self.w[:, -1]

    @property
    def top_drive_speed(self) -> np.ndarray:
        return self.w[:, 0]

    @property
    def bit_angle(self) -> np.ndarray:
        return self.phi[:, -1]

    @property
    def top_drive_angle(self) -> np.ndarray:
        return self.phi[:, 0]

    def event_times(self, kind: str) -> np.ndarray:
        return np.array([e.time for e in self.events if e.kind == kind])

    def break_loose_times(self) -> np.ndarray:
        return self.event_times("break_loose")

    def stick_times(self) -> np.ndarray:
        return self.event_times("stick")

    def peaks(self, t_from: float = 0.0, t_to: float = np.inf) -> list[Event]:
        """Recorded local maxima of the bit speed in forward slips, in [t_from, t_to]."""
        return [
            e for e in self.events
            if e.kind == "peak" and e.direction > 0 and t_from <= e.time <= t_to
        ]

    def peak_bit_speed(self, t_from: float = 0.0, t_to: float = np.inf) -> float:
        """Exact (event-located) maximum bit speed in [t_from, t_to]."""
        vals = [e.value for e in self.peaks(t_from, t_to)]
        if not vals:
            raise ValueError("no bit-speed maximum in the window")
        return float(max(vals))

    def stick_fraction(self, t_from: float, t_to: float) -> float:
        """Exact fraction of [t_from, t_to] spent stuck (from the segment list)."""
        if not t_to > t_from:
            raise ValueError("empty window")
        total = 0.0
        for seg in self.segments:
            if seg.mode == STICK:
                a, b = max(seg.t0, t_from), min(seg.t1, t_to)
                total += max(0.0, b - a)
        return total / (t_to - t_from)

    def stick_slip_period(self, t_from: float = 0.0, t_to: float = np.inf) -> float:
        """Mean interval between successive break-loose events in [t_from, t_to]."""
        tb = self.break_loose_times()
        tb = tb[(tb >= t_from) & (tb <= t_to)]
        if tb.size < 2:
            raise ValueError("fewer than two break-loose events in the window")
        return float((tb[-1] - tb[0]) / (tb.size - 1))

    def evaluate(self, times: Sequence[float] | np.ndarray) -> dict[str, np.ndarray]:
        """Evaluate the piecewise dense output at arbitrary times (within [0, t_end])."""
        return self._model.evaluate(self.segments, np.asarray(times, dtype=float))


class _Model:
    """Parameters and the smooth per-segment right-hand sides."""

    def __init__(
        self, inertia, stiffness, damping, ground_damping, *, static_torque,
        coulomb_torque, stribeck_speed, stribeck_exponent, drive_mode, speed_setpoint,
        motor_torque, kp, ki, torque_limit, anti_windup=False,
    ) -> None:
        self.J = np.asarray(inertia, dtype=float)
        self.k = np.asarray(stiffness, dtype=float)
        self.c = np.asarray(damping, dtype=float)
        self.g = np.asarray(ground_damping, dtype=float)
        n = self.J.size
        if n < 2:
            raise ValueError("need at least two inertias (top drive and bit)")
        if self.k.size != n - 1 or self.c.size != n - 1 or self.g.size != n:
            raise ValueError("inconsistent list lengths")
        if np.any(self.J <= 0):
            raise ValueError("inertias must be positive")
        if drive_mode not in DRIVE_MODES:
            raise ValueError(f"unknown drive mode {drive_mode!r}")
        if static_torque < coulomb_torque or coulomb_torque < 0:
            raise ValueError("need 0 <= coulomb_torque <= static_torque")
        self.n = n
        self.Ma = float(static_torque)
        self.M0 = float(coulomb_torque)
        self.ws = float(stribeck_speed)
        self.sigma = float(stribeck_exponent)
        self.mode = drive_mode
        self.w_sp = float(speed_setpoint)
        self.M = float(motor_torque)
        self.kp, self.ki, self.L = float(kp), float(ki), float(torque_limit)
        self.has_integral = drive_mode == "pi_speed"
        self.anti_windup = bool(anti_windup)

    # -- state layout: y = [phi_0..phi_N, w_0..w_N, (integral of e)] ---------
    def split(self, y):
        n = self.n
        return y[:n], y[n:2 * n]

    def friction_magnitude(self, v):
        """|m_f| at slip speed magnitude v >= 0 (eq. (5))."""
        v = np.maximum(v, 0.0)
        return self.M0 + (self.Ma - self.M0) * np.exp(-((v / self.ws) ** self.sigma))

    def pi_raw(self, y):
        """Unsaturated PI output kp e + ki I (pi_speed only)."""
        return self.kp * (self.w_sp - y[self.n]) + self.ki * y[2 * self.n]

    def motor(self, y, sat):
        if self.mode == "torque":
            return self.M
        if self.mode == "pi_speed":
            return sat * self.L if sat else self.pi_raw(y)
        return 0.0  # ideal_speed: w_0 is constrained, no dynamics

    def spring_torques(self, phi, w):
        return self.k * (phi[:-1] - phi[1:]) + self.c * (w[:-1] - w[1:])

    def t_ext(self, y):
        """tau_{N-1} with w_N = 0: the torque the string applies to the bit."""
        n = self.n
        return self.k[-1] * (y[n - 2] - y[n - 1]) + self.c[-1] * y[2 * n - 2]

    def accelerations(self, y, mode, sign, sat):
        phi, w = self.split(y)
        tau = self.spring_torques(phi, w)
        net = -self.g * w
        net[:-1] -= tau
        net[1:] += tau
        net[0] += self.motor(y, sat)
        if mode == SLIP:
            net[-1] -= sign * self.friction_magnitude(sign * w[-1])
        acc = net / self.J
        if self.mode == "ideal_speed":
            acc[0] = 0.0
        if mode == STICK:
            acc[-1] = 0.0
        return acc

    def rhs(self, mode, sign, sat, frozen):
        n = self.n

        def f(t, y):
            dy = np.empty_like(y)
            dy[:n] = y[n:2 * n]
            dy[n:2 * n] = self.accelerations(y, mode, sign, sat)
            if mode == STICK:
                dy[n - 1] = 0.0
            if self.has_integral:
                dy[2 * n] = 0.0 if frozen else self.w_sp - y[n]
            return dy

        return f

    def events(self, mode, sign, sat, frozen):
        """(functions, kinds) of the events for one segment; extremum is non-terminal."""
        n = self.n
        funcs, kinds = [], []

        def add(fun, kind, terminal, direction):
            fun.terminal = terminal
            fun.direction = direction
            funcs.append(fun)
            kinds.append(kind)

        if mode == SLIP:
            add(lambda t, y: sign * y[2 * n - 1], "stop", True, -1)
            add(
                lambda t, y: sign * self.accelerations(y, mode, sign, sat)[-1],
                "peak", False, -1,
            )
        else:
            add(lambda t, y: self.t_ext(y) - self.Ma, "break+", True, 1)
            add(lambda t, y: self.t_ext(y) + self.Ma, "break-", True, -1)
        if self.mode == "pi_speed":
            if sat == 0:
                add(lambda t, y: self.pi_raw(y) - self.L, "sat+", True, 1)
                add(lambda t, y: self.pi_raw(y) + self.L, "sat-", True, -1)
            elif sat > 0:
                add(lambda t, y: self.pi_raw(y) - self.L, "desat", True, -1)
            else:
                add(lambda t, y: self.pi_raw(y) + self.L, "desat", True, 1)
            if sat and self.anti_windup:
                # frozen while sat * e > 0: the error drives the raw output further out
                if frozen:
                    add(lambda t, y: sat * (self.w_sp - y[n]), "unfreeze", True, -1)
                else:
                    add(lambda t, y: sat * (self.w_sp - y[n]), "freeze", True, 1)
        return funcs, kinds

    def evaluate(self, segments, times):
        n = self.n
        m = times.size
        width = 2 * n + (1 if self.has_integral else 0)
        y_all = np.empty((m, width))
        mode_of = np.empty(m, dtype=object)
        sign_of = np.zeros(m, dtype=int)
        sat_of = np.zeros(m, dtype=int)
        assigned = np.zeros(m, dtype=bool)
        for i, seg in enumerate(segments):
            last = i == len(segments) - 1
            sel = (times >= seg.t0) & ((times <= seg.t1) if last else (times < seg.t1))
            sel &= ~assigned
            if not np.any(sel):
                continue
            ts = times[sel]
            y_all[sel] = seg.sol(ts).T if seg.t1 > seg.t0 else seg.y0[None, :]
            if seg.mode == STICK:
                y_all[sel, n - 1] = seg.y0[n - 1]
                y_all[sel, 2 * n - 1] = 0.0
            mode_of[sel] = seg.mode
            sign_of[sel] = seg.sign
            sat_of[sel] = seg.sat
            assigned |= sel
        if not np.all(assigned):
            raise ValueError("times outside the simulated interval")
        if self.mode == "ideal_speed":
            y_all[:, n] = self.w_sp
            y_all[:, 0] = segments[0].y0[0] + self.w_sp * times
        phi, w = y_all[:, :n], y_all[:, n:2 * n]
        tau = self.k * (phi[:, :-1] - phi[:, 1:]) + self.c * (w[:, :-1] - w[:, 1:])
        stuck = np.array([md == STICK for md in mode_of])
        fric = np.where(
            stuck, tau[:, -1], sign_of * self.friction_magnitude(sign_of * w[:, -1])
        )
        bit_torque = np.where(stuck, 0.0, tau[:, -1] - self.g[-1] * w[:, -1] - fric)
        if self.mode == "ideal_speed":
            motor = tau[:, 0] + self.g[0] * self.w_sp
        elif self.mode == "torque":
            motor = np.full(m, self.M)
        else:
            raw = self.kp * (self.w_sp - w[:, 0]) + self.ki * y_all[:, 2 * n]
            motor = np.where(sat_of > 0, self.L, np.where(sat_of < 0, -self.L, raw))
        out = {
            "t": times,
            "phi": phi.copy(),
            "w": w.copy(),
            "string_torque": tau[:, 0].copy(),
            "bit_external_torque": tau[:, -1].copy(),
            "friction_torque": fric,
            "bit_torque": bit_torque,
            "motor_torque": motor,
            "stuck": stuck,
        }
        if self.has_integral:
            out["integral"] = y_all[:, 2 * n].copy()
        return out


def simulate_reference(
    inertia: Sequence[float],
    stiffness: Sequence[float],
    damping: Sequence[float],
    ground_damping: Sequence[float],
    *,
    static_torque: float,
    coulomb_torque: float,
    stribeck_speed: float,
    stribeck_exponent: float = 1.0,
    drive_mode: str = "ideal_speed",
    speed_setpoint: float = 50.0,
    motor_torque: float = 0.0,
    kp: float = 0.0,
    ki: float = 0.0,
    torque_limit: float = np.inf,
    anti_windup: bool = False,
    initial_angle: Sequence[float] | None = None,
    initial_speed: Sequence[float] | None = None,
    initial_integral: float = 0.0,
    t_end: float,
    sample_dt: float,
    rtol: float = 1e-11,
    atol_angle: float = 1e-9,
    atol_speed: float = 1e-10,
    method: str = "DOP853",
    max_segments: int = 100000,
) -> ReferenceResult:
    """Integrate the stick-slip chain event by event and sample it on a grid.

    Parameters mirror the lumped model: ``inertia`` (N+1, top drive first),
    ``stiffness``/``damping`` (N, element i between inertia i and i+1,
    damping relative), ``ground_damping`` (N+1). Friction: ``static_torque``
    Ma, ``coulomb_torque`` M0, ``stribeck_speed`` ws, ``stribeck_exponent``
    sigma. Drive: ``drive_mode`` in ``ideal_speed`` / ``torque`` /
    ``pi_speed`` with ``speed_setpoint`` (rad/s), ``motor_torque`` (N·m, torque
    mode), ``kp``/``ki``/``torque_limit`` (pi_speed; ``anti_windup`` holds the
    integral while the raw output is beyond the limit and the error pushes it
    further out).

    The initial state defaults to rest (all angles and speeds 0). In
    ``ideal_speed`` the top-drive speed is the setpoint from t = 0 on whatever
    ``initial_speed[0]`` says. If the bit starts at zero speed it sticks when
    ``|T_ext| < Ma`` and otherwise slips in the direction of ``T_ext``.

    Samples are taken at ``t = i * sample_dt`` for i = 0..floor(t_end/sample_dt)
    (integer multiples, no accumulated drift). Returns a
    :class:`ReferenceResult` with the sampled outputs, the events and the
    piecewise dense solution.
    """
    model = _Model(
        inertia, stiffness, damping, ground_damping, static_torque=static_torque,
        coulomb_torque=coulomb_torque, stribeck_speed=stribeck_speed,
        stribeck_exponent=stribeck_exponent, drive_mode=drive_mode,
        speed_setpoint=speed_setpoint, motor_torque=motor_torque, kp=kp, ki=ki,
        torque_limit=torque_limit, anti_windup=anti_windup,
    )
    n = model.n
    phi0 = np.zeros(n) if initial_angle is None else np.asarray(initial_angle, float).copy()
    w0 = np.zeros(n) if initial_speed is None else np.asarray(initial_speed, float).copy()
    if phi0.size != n or w0.size != n:
        raise ValueError("initial state has the wrong length")
    if drive_mode == "ideal_speed":
        w0[0] = model.w_sp
    y = np.concatenate([phi0, w0, [initial_integral] if model.has_integral else []])

    atol = np.concatenate(
        [np.full(n, atol_angle), np.full(n, atol_speed)]
        + ([np.array([atol_angle])] if model.has_integral else [])
    )

    # initial modes
    events: list[Event] = []
    if y[2 * n - 1] != 0.0:
        mode, sign = SLIP, int(np.sign(y[2 * n - 1]))
    else:
        te = model.t_ext(y)
        if abs(te) < model.Ma:
            mode, sign = STICK, 0
        else:
            mode, sign = SLIP, int(np.sign(te))
            events.append(Event(0.0, "break_loose", sign))
    sat, frozen = 0, False
    if drive_mode == "pi_speed":
        raw = model.pi_raw(y)
        sat = 1 if raw > model.L else (-1 if raw < -model.L else 0)
        frozen = model.anti_windup and sat * (model.w_sp - y[n]) > 0

    segments: list[_Segment] = []
    t = 0.0
    while t < t_end:
        if len(segments) >= max_segments:
            raise RuntimeError("too many segments (Zeno behaviour?)")
        funcs, kinds = model.events(mode, sign, sat, frozen)
        sol = solve_ivp(
            model.rhs(mode, sign, sat, frozen), (t, t_end), y, method=method, rtol=rtol,
            atol=atol, dense_output=True, events=funcs,
        )
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        t1 = float(sol.t[-1])
        seg = _Segment(t, t1, mode, sign, sat, frozen, sol.sol, y.copy())
        segments.append(seg)
        for kind, tev, yev in zip(kinds, sol.t_events, sol.y_events, strict=True):
            if kind == "peak":
                for ti, yi in zip(tev, yev, strict=True):
                    events.append(Event(float(ti), "peak", sign, float(yi[2 * n - 1])))
        if sol.status == 0:  # reached t_end
            break
        # which terminal event fired (the earliest; ties are practically impossible)
        fired = [
            (float(tev[-1]), kind, yev[-1])
            for kind, tev, yev in zip(kinds, sol.t_events, sol.y_events, strict=True)
            if kind != "peak" and tev.size
        ]
        t_ev, kind, y_ev = min(fired, key=lambda item: item[0])
        y = np.array(y_ev, dtype=float)
        if mode == STICK:
            y[2 * n - 1] = 0.0
            y[n - 1] = seg.y0[n - 1]
        if kind == "stop":
            y[2 * n - 1] = 0.0
            te = model.t_ext(y)
            if abs(te) < model.Ma:
                mode, sign = STICK, 0
                events.append(Event(t_ev, "stick", 0))
            else:
                mode, sign = SLIP, int(np.sign(te))
                events.append(Event(t_ev, "reversal", sign))
        elif kind in ("break+", "break-"):
            mode, sign = SLIP, (1 if kind == "break+" else -1)
            events.append(Event(t_ev, "break_loose", sign))
        elif kind in ("sat+", "sat-"):
            sat = 1 if kind == "sat+" else -1
            frozen = model.anti_windup and sat * (model.w_sp - y[n]) > 0
            events.append(Event(t_ev, "saturation", sat))
        elif kind == "desat":
            sat, frozen = 0, False
            events.append(Event(t_ev, "desaturation", 0))
        elif kind in ("freeze", "unfreeze"):
            frozen = kind == "freeze"
            events.append(Event(t_ev, kind, sat))
        t = t_ev
    events.sort(key=lambda e: e.time)

    n_samples = int(np.floor(t_end / sample_dt + 1e-9)) + 1
    times = np.arange(n_samples) * sample_dt
    times = times[times <= t_end + 1e-12]
    times[-1] = min(times[-1], t_end)
    out = model.evaluate(segments, times)
    return ReferenceResult(
        t=out["t"], phi=out["phi"], w=out["w"], string_torque=out["string_torque"],
        bit_external_torque=out["bit_external_torque"],
        friction_torque=out["friction_torque"], bit_torque=out["bit_torque"],
        motor_torque=out["motor_torque"], stuck=out["stuck"], events=events,
        segments=segments, _model=model,
    )


# ---------------------------------------------------------------------------
# Metrics computed from sampled trajectories (usable on the package's output).
# ---------------------------------------------------------------------------


def _window(t: np.ndarray, t_from: float, t_to: float) -> np.ndarray:
    sel = (t >= t_from) & (t <= t_to)
    if not np.any(sel):
        raise ValueError("empty window")
    return sel


def sampled_peak(t: np.ndarray, bit_speed: np.ndarray, t_from: float, t_to: float) -> float:
    """Maximum sampled bit speed in [t_from, t_to]."""
    return float(np.max(np.asarray(bit_speed)[_window(np.asarray(t), t_from, t_to)]))


def sampled_stick_fraction(
    t: np.ndarray, bit_speed: np.ndarray, t_from: float, t_to: float
) -> float:
    """Fraction of samples in [t_from, t_to] whose bit speed is exactly 0.0."""
    sel = _window(np.asarray(t), t_from, t_to)
    return float(np.mean(np.asarray(bit_speed)[sel] == 0.0))


def stick_runs(t: np.ndarray, stuck: np.ndarray) -> list[tuple[float, float]]:
    """(first stuck sample time, last stuck sample time) of each run of stuck samples."""
    s = np.asarray(stuck, dtype=bool).astype(np.int8)
    t = np.asarray(t)
    d = np.diff(np.concatenate([[0], s, [0]]))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def sampled_break_loose_times(
    t: np.ndarray, stuck: np.ndarray, external_torque: np.ndarray | None = None,
    static_torque: float | None = None,
) -> np.ndarray:
    """Break-loose instants estimated from samples.

    Without torque information: the time of the first non-stuck sample after
    a stuck run (resolution one sample). With ``external_torque`` (the torque
    on the stuck bit, e.g. the friction torque while stuck) and
    ``static_torque``: the last two stuck samples are extrapolated linearly to
    ``|T| = Ma`` (exact when the torque ramps linearly, as for an ideal top
    drive), clipped to the interval between the samples.
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(stuck, dtype=bool)
    idx = np.flatnonzero(s[:-1] & ~s[1:])  # last stuck sample before a slip
    out = []
    for i in idx:
        tb = t[i + 1]
        if external_torque is not None and static_torque is not None and i >= 1 and s[i - 1]:
            q = np.abs(np.asarray(external_torque, dtype=float))
            slope = (q[i] - q[i - 1]) / (t[i] - t[i - 1])
            if slope > 0:
                tb = min(max(t[i] + (static_torque - q[i]) / slope, t[i]), t[i + 1])
        out.append(tb)
    return np.asarray(out)


def mean_period(times: np.ndarray) -> float:
    """Mean interval of a sorted sequence of event times."""
    times = np.asarray(times, dtype=float)
    if times.size < 2:
        raise ValueError("need at least two events")
    return float((times[-1] - times[0]) / (times.size - 1))
