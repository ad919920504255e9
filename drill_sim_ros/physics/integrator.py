"""Fixed-step, event-locating integrator for the torsional chain with bit stick-slip.

The state vector is ``x = [phi_0..phi_N, w_0..w_N, z]`` (rad, rad/s, and z = ∫(w_sp - w_0) dt
for the PI drive, rad). The bit is in one of three modes: slipping forward (+1), slipping
backward (-1) or stuck (0). Within a mode the right-hand side is smooth: in slip the sign of
the friction of eq. (5) is fixed for the whole segment, and in stick the bit is clamped
(w_N = 0 exactly, friction = the string's torque, eq. (4)). Each fixed step of ``dt`` is
split into ``nsub`` classical RK4 substeps; when a substep ends past an event (the bit speed
reaching zero, or the string torque on a stuck bit exceeding Ma) the event instant inside the
substep is found by Illinois regula falsi on the RK4 step length, the mode is switched there,
and the rest of the substep is integrated in the new mode. Everything is deterministic: the
same inputs give bit-identical outputs, whether the steps are taken one at a time or in
blocks.

The kernel is compiled without numba's reference-counting runtime (``_nrt=False``): it
allocates nothing, and without the runtime the array arguments of the inner calls are not
reference-counted on every call (that was most of the cost of a step). The right-hand side
and the functions it calls are inlined into the RK4 step (another ~15 %). For two inertias
(the paper's model) the RK4 step keeps its stages in registers instead of work arrays, and
the step loop is compiled once per top-drive model so that the drive's branches fold away:
each about 1.3x on the paper's case, with the same operations in the same order, so the
same bits. The N-inertia RK4 step stays a call from the step loop: inlining it there too
was ~5 % faster at 50 inertias but tripled the compile time of each drive model's loop.
"""

from __future__ import annotations

import math

from numba import njit

from .drive import DRIVE_MODES, IDEAL_SPEED, PI_SPEED, TORQUE
from .friction import stribeck_magnitude

#: Columns of an output row, SI units (s, rad, rad/s, N·m; ``stuck`` is 1.0 or 0.0).
OUTPUT_FIELDS = (
    "time", "top_drive_angle", "top_drive_speed", "bit_angle", "bit_speed",
    "string_torque", "friction_torque", "bit_torque", "motor_torque", "stuck",
)
N_OUT = len(OUTPUT_FIELDS)
#: Column index of each output field: ``rows[:, COLUMN["bit_speed"]]``.
COLUMN = {name: i for i, name in enumerate(OUTPUT_FIELDS)}
# The same indices as plain ints for the compiled code (numba freezes them as constants).
_TIME, _TD_ANGLE, _TD_SPEED, _BIT_ANGLE, _BIT_SPEED = (COLUMN[f] for f in OUTPUT_FIELDS[:5])
_STRING, _FRICTION, _BIT_TORQUE, _MOTOR, _STUCK = (COLUMN[f] for f in OUTPUT_FIELDS[5:])

# Layout of the ``fr`` (friction) and ``ctl`` (drive and commands) parameter vectors.
F_STATIC, F_COULOMB, F_WS, F_SIGMA, F_FLAT = range(5)  # F_FLAT: friction.flat_ratio
C_KP, C_KI, C_LIMIT, C_SPEED, C_TORQUE, C_JUMP = range(6)
N_CTL = 6
MAX_EVENTS_PER_SUBSTEP = 8
MAX_H_LAMBDA = 0.5  # RK4 substep h times the fastest rate |lambda|: stable and accurate
THETA_TOLERANCE = 1e-13


@njit(cache=True, _nrt=False)
def _copy(src, dst):
    """dst[:] = src, element by element (a slice copy would need numba's runtime)."""
    for j in range(src.shape[0]):
        dst[j] = src[j]


@njit(cache=True, _nrt=False, inline="always")
def _motor_torque(speed, z, drive, ctl):
    """Motor torque M (N·m) at top-drive speed ``speed`` (rad/s) and PI integral ``z`` (rad)
    for the PI and torque drives (ideal speed: unused)."""
    if drive == TORQUE:
        return ctl[C_TORQUE]
    if drive == PI_SPEED:
        u = ctl[C_KP] * (ctl[C_SPEED] - speed) + ctl[C_KI] * z
        return min(max(u, -ctl[C_LIMIT]), ctl[C_LIMIT])
    return 0.0


@njit(cache=True, _nrt=False, inline="always")
def _integral_rate(speed, z, drive, ctl):
    """dz/dt of the PI drive (rad/s): the speed error, held at 0 while the output is saturated
    and the error would drive it further (anti-windup); 0 for the other drives."""
    if drive != PI_SPEED:
        return 0.0
    e = ctl[C_SPEED] - speed
    u = ctl[C_KP] * e + ctl[C_KI] * z
    lim = ctl[C_LIMIT]
    if (u > lim and e > 0.0) or (u < -lim and e < 0.0):
        return 0.0
    return e


@njit(cache=True, _nrt=False, inline="always")
def _bit_acceleration(spring, wb, mode, jb, gb, fr):
    """The bit's dw/dt (rad/s^2) under torque ``spring`` (N·m) from the string above, eq. (6):
    0 when stuck (mode 0), else with the friction of eq. (5) against the slip direction."""
    if mode == 0:
        return 0.0
    s = float(mode)
    f = stribeck_magnitude(max(s * wb, 0.0), fr[F_STATIC], fr[F_COULOMB], fr[F_WS],
                           fr[F_SIGMA], fr[F_FLAT])
    return (spring - gb * wb) / jb - s * f / jb


@njit(cache=True, _nrt=False, inline="always")
def _rhs(x, wb, mode, inertia, stiffness, damping, ground, fr, drive, ctl, dx):
    """dx/dt in mode ``mode``: eq. (6) generalised to N springs; returns the bit's
    acceleration. ``wb`` is x's bit speed, passed in a register: the friction's chain of
    divisions and exp from one RK4 stage to the next is the step's critical path, and a
    trip through memory (a store, then a load that has to wait for it) lengthens it."""
    n = inertia.shape[0]
    b = n - 1
    prev = _motor_torque(x[n], x[2 * n], drive, ctl)
    for i in range(b):
        tau = stiffness[i] * (x[i] - x[i + 1]) + damping[i] * (x[n + i] - x[n + i + 1])
        dx[i] = x[n + i]
        dx[n + i] = (prev - tau - ground[i] * x[n + i]) / inertia[i]
        prev = tau
    # no spring below the bit (prev is prev - 0.0); stuck, the bit is clamped
    acc = _bit_acceleration(prev, wb, mode, inertia[b], ground[b], fr)
    dx[b] = wb if mode != 0 else 0.0
    dx[n + b] = acc
    dx[2 * n] = _integral_rate(x[n], x[2 * n], drive, ctl)
    if drive == IDEAL_SPEED:
        dx[n] = 0.0
    return acc


@njit(cache=True, _nrt=False)
def _rk4(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, work, out):
    """One classical RK4 step of length ``h`` from ``x`` into ``out`` (work: 5 rows). The
    bit speed of each stage's state is computed again in a register, the same operations
    as the stage loop's (``_rhs``)."""
    m = x.shape[0]
    w = m - 2  # the bit speed's index
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    a = _rhs(x, x[w], mode, inertia, stiffness, damping, ground, fr, drive, ctl, k1)
    for j in range(m):
        tmp[j] = x[j] + 0.5 * h * k1[j]
    a = _rhs(tmp, x[w] + 0.5 * h * a, mode, inertia, stiffness, damping, ground, fr, drive,
             ctl, k2)
    for j in range(m):
        tmp[j] = x[j] + 0.5 * h * k2[j]
    a = _rhs(tmp, x[w] + 0.5 * h * a, mode, inertia, stiffness, damping, ground, fr, drive,
             ctl, k3)
    for j in range(m):
        tmp[j] = x[j] + h * k3[j]
    _rhs(tmp, x[w] + h * a, mode, inertia, stiffness, damping, ground, fr, drive, ctl, k4)
    for j in range(m):
        out[j] = x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@njit(cache=True, _nrt=False)
def _rhs_two(p0, p1, w0, w1, z, mode, j0, j1, k, c, g0, g1, fr, drive, ctl):
    """``_rhs`` for two inertias with the state in registers: the same operations in the
    same order (so the same bits); returns (dphi_0, dphi_1, dw_0, dw_1, dz)."""
    tau = k * (p0 - p1) + c * (w0 - w1)
    dw0 = 0.0
    if drive != IDEAL_SPEED:
        dw0 = (_motor_torque(w0, z, drive, ctl) - tau - g0 * w0) / j0
    return (w0, w1 if mode != 0 else 0.0, dw0, _bit_acceleration(tau, w1, mode, j1, g1, fr),
            _integral_rate(w0, z, drive, ctl))


@njit(cache=True, _nrt=False, inline="always")
def _rk4_two(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, out):
    """``_rk4`` for two inertias, every stage in registers (bit-identical to ``_rk4``)."""
    j0, j1, k, c, g0, g1 = (inertia[0], inertia[1], stiffness[0], damping[0], ground[0],
                            ground[1])
    p0, p1, w0, w1, z = x[0], x[1], x[2], x[3], x[4]
    a0, a1, a2, a3, a4 = _rhs_two(p0, p1, w0, w1, z, mode, j0, j1, k, c, g0, g1, fr, drive,
                                  ctl)
    hh = 0.5 * h
    b0, b1, b2, b3, b4 = _rhs_two(p0 + hh * a0, p1 + hh * a1, w0 + hh * a2, w1 + hh * a3,
                                  z + hh * a4, mode, j0, j1, k, c, g0, g1, fr, drive, ctl)
    c0, c1, c2, c3, c4 = _rhs_two(p0 + hh * b0, p1 + hh * b1, w0 + hh * b2, w1 + hh * b3,
                                  z + hh * b4, mode, j0, j1, k, c, g0, g1, fr, drive, ctl)
    d0, d1, d2, d3, d4 = _rhs_two(p0 + h * c0, p1 + h * c1, w0 + h * c2, w1 + h * c3,
                                  z + h * c4, mode, j0, j1, k, c, g0, g1, fr, drive, ctl)
    h6 = h / 6.0
    out[0] = p0 + h6 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
    out[1] = p1 + h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
    out[2] = w0 + h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
    out[3] = w1 + h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
    out[4] = z + h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)


@njit(cache=True, _nrt=False, inline="always")
def _substep(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, work, out):
    """One RK4 step of length ``h`` from ``x`` into ``out``: the register kernel for two
    inertias (the paper's model), the array kernel for more."""
    if inertia.shape[0] == 2:
        _rk4_two(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, out)
    else:
        _rk4(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, work, out)


@njit(cache=True, _nrt=False)
def bit_load(x, stiffness, damping, n):
    """Torque the string applies to the bit with the bit held still (N·m), eq. (4)'s M_e."""
    b = n - 1
    return stiffness[b - 1] * (x[b - 1] - x[b]) + damping[b - 1] * x[n + b - 1]


@njit(cache=True, _nrt=False)
def _event(x, mode, stiffness, damping, n, static):
    """Event function: > 0 inside the mode, crosses zero at its end."""
    if mode != 0:
        return mode * x[2 * n - 1]
    return static - abs(bit_load(x, stiffness, damping, n))


@njit(cache=True, _nrt=False)
def _ended(ev, mode):
    """Whether event value ``ev`` means the mode has ended (the stick limit is |M_e| > Ma)."""
    return ev <= 0.0 if mode != 0 else ev < 0.0


@njit(cache=True, _nrt=False)
def _next_mode(x, mode, stiffness, damping, n, static):
    """Mode after an event at state ``x`` (clamps the bit speed to 0.0 when it stops)."""
    if mode != 0:
        x[2 * n - 1] = 0.0
    load = bit_load(x, stiffness, damping, n)
    if mode != 0 and abs(load) <= static:
        return 0
    return 1 if load > 0.0 else -1


@njit(cache=True, _nrt=False)
def _locate(x, h, f0, f1, mode, inertia, stiffness, damping, ground, fr, drive, ctl, work,
            trial, probe):
    """Event time as a fraction theta of ``h``; ``trial`` gets the state just past it."""
    n = inertia.shape[0]
    lo, flo, hi, fhi = 0.0, f0, 1.0, f1
    side = 0
    while hi - lo > THETA_TOLERANCE:
        theta = illinois_point(lo, flo, hi, fhi)
        _substep(x, theta * h, mode, inertia, stiffness, damping, ground, fr, drive, ctl,
                 work, probe)
        f = _event(probe, mode, stiffness, damping, n, fr[F_STATIC])
        ended = _ended(f, mode)
        if ended:
            _copy(probe, trial)
        lo, flo, hi, fhi, side = illinois_bracket(theta, f, ended, lo, flo, hi, fhi, side)
        if ended and f == 0.0:
            break
    return hi


@njit(cache=True, _nrt=False, inline="always")
def illinois_point(lo, flo, hi, fhi):
    """The next trial fraction of a bracket [lo, hi] (regula falsi, bisection if outside)."""
    theta = hi - fhi * (hi - lo) / (fhi - flo)
    if not (lo < theta < hi):
        theta = 0.5 * (lo + hi)
    return theta


@njit(cache=True, _nrt=False, inline="always")
def illinois_bracket(theta, f, ended, lo, flo, hi, fhi, side):
    """The bracket after the event function is ``f`` at ``theta`` (``ended``: past the
    event); Illinois halves the end that stayed twice in a row."""
    if ended:
        if side == -1:
            flo *= 0.5
        return lo, flo, theta, f, -1
    if side == 1:
        fhi *= 0.5
    return theta, f, hi, fhi, 1


@njit(cache=True, _nrt=False)
def write_outputs(x, mode, time, inertia, stiffness, damping, ground, fr, drive, ctl, dt, row):
    """Fill one output row (OUTPUT_FIELDS) from the state at ``time``; eq. (8)."""
    n = inertia.shape[0]
    b = n - 1
    surface = stiffness[0] * (x[0] - x[1]) + damping[0] * (x[n] - x[n + 1])
    at_bit = stiffness[b - 1] * (x[b - 1] - x[b]) + damping[b - 1] * (x[n + b - 1] - x[n + b])
    if mode == 0:
        friction = at_bit
    else:
        friction = mode * stribeck_magnitude(abs(x[n + b]), fr[F_STATIC], fr[F_COULOMB],
                                             fr[F_WS], fr[F_SIGMA], fr[F_FLAT])
    if drive == IDEAL_SPEED:
        # Torque that keeps the top drive on its setpoint: string + ground damping, plus
        # the inertial torque of this step's setpoint change averaged over the step.
        motor = surface + ground[0] * x[n] + inertia[0] * ctl[C_JUMP] / dt
    else:
        motor = _motor_torque(x[n], x[2 * n], drive, ctl)
    row[_TIME] = time
    row[_TD_ANGLE] = x[0]
    row[_TD_SPEED] = x[n]
    row[_BIT_ANGLE] = x[b]
    row[_BIT_SPEED] = x[n + b]
    row[_STRING] = surface
    row[_FRICTION] = friction
    row[_BIT_TORQUE] = at_bit - friction
    row[_MOTOR] = motor
    row[_STUCK] = 1.0 if mode == 0 else 0.0


def advance(x, mode, inertia, stiffness, damping, ground, fr, drive, ctl, dt, nsub, nsteps,
            every, step0, out, work):
    """Integrate ``nsteps`` steps of ``dt`` from step number ``step0``; return the new mode.

    Commands in ``ctl`` are held over the steps. A row of ``out`` is written after each step
    whose number (counted from t = 0) is a multiple of ``every``. ``work`` has 8 rows. The
    step loop is compiled for each top-drive model on its first use (cached on disk).
    """
    return _STEP_LOOPS[drive](x, mode, inertia, stiffness, damping, ground, fr, ctl, dt,
                              nsub, nsteps, every, step0, out, work)


def _step_loop(drive: int):
    """The step loop with ``drive`` a constant: the drive's branches in the right-hand side
    fold away (about 15 % of a step of the paper's case)."""
    @njit(cache=True, _nrt=False)
    def loop(x, mode, inertia, stiffness, damping, ground, fr, ctl, dt, nsub, nsteps, every,
             step0, out, work):
        return _advance(x, mode, inertia, stiffness, damping, ground, fr, drive, ctl, dt,
                        nsub, nsteps, every, step0, out, work)
    return loop


_STEP_LOOPS = tuple(_step_loop(code) for code in range(len(DRIVE_MODES)))


@njit(cache=True, _nrt=False, inline="always")
def _advance(x, mode, inertia, stiffness, damping, ground, fr, drive, ctl, dt, nsub, nsteps,
             every, step0, out, work):
    """``advance``'s step loop (inlined into ``_step_loop``'s compiled functions)."""
    n = inertia.shape[0]
    h = dt / nsub
    trial, probe = work[5], work[6]
    static = fr[F_STATIC]
    row = 0
    left = every - step0 % every  # steps until the next row (no division in the loop)
    for s in range(nsteps):
        ctl[C_JUMP] = 0.0
        if drive == IDEAL_SPEED:
            ctl[C_JUMP] = ctl[C_SPEED] - x[n]
            x[n] = ctl[C_SPEED]
        if mode == 0 and _ended(_event(x, 0, stiffness, damping, n, static), 0):
            mode = _next_mode(x, 0, stiffness, damping, n, static)  # Ma lowered while stuck
        for _ in range(nsub):
            remaining = h
            events = 0
            while remaining > 0.0:
                _substep(x, remaining, mode, inertia, stiffness, damping, ground, fr, drive,
                         ctl, work, trial)
                f1 = _event(trial, mode, stiffness, damping, n, static)
                if events >= MAX_EVENTS_PER_SUBSTEP or not _ended(f1, mode):
                    _copy(trial, x)
                    break
                events += 1
                f0 = _event(x, mode, stiffness, damping, n, static)
                if _ended(f0, mode) or f0 == 0.0:
                    # The mode cannot even start here: decide again from this state.
                    mode = _next_mode(x, mode, stiffness, damping, n, static)
                    continue
                theta = _locate(x, remaining, f0, f1, mode, inertia, stiffness, damping,
                                ground, fr, drive, ctl, work, trial, probe)
                _copy(trial, x)
                mode = _next_mode(x, mode, stiffness, damping, n, static)
                remaining *= 1.0 - theta
        left -= 1
        if left == 0:
            write_outputs(x, mode, (step0 + s + 1) * dt, inertia, stiffness, damping, ground,
                          fr, drive, ctl, dt, out[row])
            row += 1
            left = every
    return mode


def substeps(dt: float, spectral_radius: float) -> int:
    """RK4 substeps per step so that h·|lambda|max <= MAX_H_LAMBDA (stable, accurate)."""
    return max(1, math.ceil(dt * spectral_radius / MAX_H_LAMBDA))
