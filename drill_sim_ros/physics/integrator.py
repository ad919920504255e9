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
reference-counted on every call, which would otherwise dominate the cost of a step. The
right-hand side and the functions it calls are inlined into the RK4 step. For two inertias
(the paper's model) the RK4 step keeps its stages in registers instead of work arrays, and
the step loop is compiled once per top-drive model so that the drive's branches fold away;
both keep the same operations in the same order, so the same bits. The N-inertia RK4 step
stays a call from the step loop: inlining it there too triples the compile time of each
drive model's loop for a small gain at 50 inertias.

One case's step is latency-bound: each RK4 stage's bit speed goes through a division and
the Stribeck exp into the next stage. ``advance_pair`` advances two two-inertia cases
together with their stages interleaved, so that the core works on one while the other
waits; each case stays bit-identical to it run alone, and ``drill-sim sweep`` runs its cases
in such pairs. The exp is compiled in (``exponential.exp``, the C library's bits without its
call), and the pair's loop is compiled a second time for cases whose Stribeck ws and sigma
are 1 (``_with_unit_stribeck``), so that the division and the power call fold away. What
each of these gives in cases per second is measured by ``bench/bench_physics.py`` and
``bench/bench_sweep.py`` and tabulated in docs/performance.md.

numba compiles a loop on its first use on a machine and caches it on disk; that first
compile is what a new user waits for (``bench/bench_coldstart.py``). It is kept short by
what the loops leave out rather than by a lower optimisation: numba's IR inlining reruns
its front end at every call site, so only small functions are inlined there, and larger
ones are calls that LLVM inlines (``_rhs_two``) or that run rarely (``_event_substep``); a
two-inertia loop prunes the array RK4 step by type (``_substep``); numba's literal
arguments, which compile a function once more per constant, are avoided in calls.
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
#: Rows of the step loop's ``work`` array (RK4 stages, trial step, event probe).
WORK_ROWS = 8
MAX_EVENTS_PER_SUBSTEP = 8
MAX_H_LAMBDA = 0.5  # RK4 substep h times the fastest rate |lambda|: stable and accurate
THETA_TOLERANCE = 1e-13


@njit(cache=True, _nrt=False)
def copy_vector(src, dst):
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
def torsion_rhs(x, wb, mode, inertia, stiffness, damping, ground, fr, drive, ctl, dx):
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
    as the stage loop's (``torsion_rhs``)."""
    m = x.shape[0]
    w = m - 2  # the bit speed's index
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    a = torsion_rhs(x, x[w], mode, inertia, stiffness, damping, ground, fr, drive, ctl, k1)
    for j in range(m):
        tmp[j] = x[j] + 0.5 * h * k1[j]
    a = torsion_rhs(tmp, x[w] + 0.5 * h * a, mode, inertia, stiffness, damping, ground, fr, drive,
             ctl, k2)
    for j in range(m):
        tmp[j] = x[j] + 0.5 * h * k2[j]
    a = torsion_rhs(tmp, x[w] + 0.5 * h * a, mode, inertia, stiffness, damping, ground, fr, drive,
             ctl, k3)
    for j in range(m):
        tmp[j] = x[j] + h * k3[j]
    torsion_rhs(tmp, x[w] + h * a, mode, inertia, stiffness, damping, ground, fr, drive, ctl, k4)
    for j in range(m):
        out[j] = x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@njit(cache=True, _nrt=False, inline="always")
def _chain_two(inertia, stiffness, damping, ground):
    """A two-inertia chain's parameters as scalars: (J_0, J_1, k, c, g_0, g_1), SI units."""
    return inertia[0], inertia[1], stiffness[0], damping[0], ground[0], ground[1]


@njit(cache=True, _nrt=False)
def _rhs_two(p0, p1, w0, w1, z, mode, j0, j1, k, c, g0, g1, fr, drive, ctl):
    """``torsion_rhs`` for two inertias with the state (phi_0, phi_1, w_0, w_1, z) in registers:
    the same operations in the same order (so the same bits); returns
    (dphi_0, dphi_1, dw_0, dw_1, dz). A call in numba's IR, which LLVM inlines where the
    stages call it, so the pair kernel's two cases still interleave; numba compiles it
    once, where inlining it in numba's IR would process it again at each of the pair
    step's eight stages (about three times the pair loop's compile time)."""
    tau = k * (p0 - p1) + c * (w0 - w1)
    dw0 = 0.0
    if drive != IDEAL_SPEED:
        dw0 = (_motor_torque(w0, z, drive, ctl) - tau - g0 * w0) / j0
    return (w0, w1 if mode != 0 else 0.0, dw0, _bit_acceleration(tau, w1, mode, j1, g1, fr),
            _integral_rate(w0, z, drive, ctl))


@njit(cache=True, _nrt=False, inline="always")
def _first_stage(s, mode, chain, fr, drive, ctl):
    """The first RK4 stage's derivative, at the state ``s`` (5-tuples; ``chain`` is
    ``_chain_two``'s)."""
    j0, j1, k, c, g0, g1 = chain
    return _rhs_two(s[0], s[1], s[2], s[3], s[4], mode, j0, j1, k, c, g0, g1, fr, drive, ctl)


@njit(cache=True, _nrt=False, inline="always")
def _stage(s, d, f, mode, chain, fr, drive, ctl):
    """A later RK4 stage's derivative, at s + f·d (``_first_stage``'s arguments)."""
    j0, j1, k, c, g0, g1 = chain
    return _rhs_two(s[0] + f * d[0], s[1] + f * d[1], s[2] + f * d[2], s[3] + f * d[3],
                    s[4] + f * d[4], mode, j0, j1, k, c, g0, g1, fr, drive, ctl)


@njit(cache=True, _nrt=False, inline="always")
def _combine_two(s, a, b, c, d, h6, out):
    """out = s + h/6·(a + 2b + 2c + d): the end of an RK4 step (``h6`` = h/6)."""
    for j in range(5):
        out[j] = s[j] + h6 * (a[j] + 2.0 * b[j] + 2.0 * c[j] + d[j])


@njit(cache=True, _nrt=False, inline="always")
def _rk4_two(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, out):
    """``_rk4`` for two inertias, every stage in registers (bit-identical to ``_rk4``)."""
    chain = _chain_two(inertia, stiffness, damping, ground)
    s = (x[0], x[1], x[2], x[3], x[4])
    hh = 0.5 * h
    a = _first_stage(s, mode, chain, fr, drive, ctl)
    b = _stage(s, a, hh, mode, chain, fr, drive, ctl)
    c = _stage(s, b, hh, mode, chain, fr, drive, ctl)
    d = _stage(s, c, h, mode, chain, fr, drive, ctl)
    _combine_two(s, a, b, c, d, h / 6.0, out)


@njit(cache=True, _nrt=False, inline="always")
def _rk4_two_pair(xa, xb, h, ma, mb, chain_a, chain_b, fra, frb, drive, ctla, ctlb, outa,
                  outb):
    """``_rk4_two`` of two independent cases, stage by stage: one case's step is a chain
    of dependent divisions and exps that leaves most of the core idle, and the other
    case's stage fills it (each case's operations are exactly those of ``_rk4_two``)."""
    sa = (xa[0], xa[1], xa[2], xa[3], xa[4])
    sb = (xb[0], xb[1], xb[2], xb[3], xb[4])
    hh = 0.5 * h
    a = _first_stage(sa, ma, chain_a, fra, drive, ctla)
    ab = _first_stage(sb, mb, chain_b, frb, drive, ctlb)
    b = _stage(sa, a, hh, ma, chain_a, fra, drive, ctla)
    bb = _stage(sb, ab, hh, mb, chain_b, frb, drive, ctlb)
    c = _stage(sa, b, hh, ma, chain_a, fra, drive, ctla)
    cb = _stage(sb, bb, hh, mb, chain_b, frb, drive, ctlb)
    d = _stage(sa, c, h, ma, chain_a, fra, drive, ctla)
    db = _stage(sb, cb, h, mb, chain_b, frb, drive, ctlb)
    h6 = h / 6.0
    _combine_two(sa, a, b, c, d, h6, outa)
    _combine_two(sb, ab, bb, cb, db, h6, outb)


def _substep_kernel(rk4_two):
    """The RK4 substep on ``rk4_two`` (a ``_rk4_two``) for two inertias."""
    @njit(cache=True, _nrt=False, inline="always")
    def substep(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, stages, out):
        """One RK4 step of length ``h`` from ``x`` into ``out``: the register kernel for
        two inertias (the paper's model) when ``stages`` is None, else the array kernel on
        those work rows. The choice is made by type when numba compiles the caller, which
        prunes the other branch: a two-inertia loop never compiles the array kernel."""
        if stages is None:
            rk4_two(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, out)
        else:
            _rk4(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, stages, out)
    return substep


#: The step loop's substep, the RK4 step inlined into it: the path of every step.
_substep = _substep_kernel(_rk4_two)
#: The event location's substep (``_locate``, ``_substep_events``), rare and not timed: a
#: call to one compiled RK4 step, in place of two more inlined copies to compile.
_event_substep = _substep_kernel(njit(cache=True, _nrt=False)(_rk4_two.py_func))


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
def mode_ended(ev, mode):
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
def _locate(x, h, f0, f1, mode, inertia, stiffness, damping, ground, fr, drive, ctl, stages,
            trial, probe):
    """Event time as a fraction theta of ``h``; ``trial`` gets the state just past it."""
    n = inertia.shape[0]
    lo, flo, hi, fhi = 0.0, f0, 1.0, f1
    side = 0
    while hi - lo > THETA_TOLERANCE:
        theta = illinois_point(lo, flo, hi, fhi)
        _event_substep(x, theta * h, mode, inertia, stiffness, damping, ground, fr, drive,
                       ctl, stages, probe)
        f = _event(probe, mode, stiffness, damping, n, fr[F_STATIC])
        ended = mode_ended(f, mode)
        if ended:
            copy_vector(probe, trial)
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
    """Fill one output row (OUTPUT_FIELDS) from the state at ``time``; eq. (8). The step
    loops pass ``drive + 0``, a plain int rather than numba's literal of their constant,
    so that they share the one copy compiled for RigModel's own first row."""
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
    whose number (counted from t = 0) is a multiple of ``every``. ``work`` has WORK_ROWS
    rows. The
    step loop is compiled for each top-drive model, and for two inertias or more, on its
    first use (cached on disk).
    """
    two = int(inertia.shape[0] == 2)
    return _STEP_LOOPS[drive][two](x, mode, inertia, stiffness, damping, ground, fr, ctl, dt,
                                   nsub, nsteps, every, step0, out, work)


def advance_pair(xa, xb, modes, chain_a, chain_b, fra, frb, drive, ctla, ctlb, dt, nsub,
                 nsteps, every, step0, outa, outb, worka, workb):
    """``advance`` of two cases of two inertias at once, each bit-identical to ``advance``
    alone, in less time per case than two calls (docs/performance.md has the figures).

    The cases share the drive model, ``dt``, the substeps, the step count and the row
    stride; each has its own state, ``modes[k]`` (updated), chain (a tuple ``(inertia,
    stiffness, damping, ground)``), friction, commands, rows and work rows.
    """
    unit = int(_unit_stribeck(fra) and _unit_stribeck(frb))
    _PAIR_LOOPS[drive][unit](xa, xb, modes, chain_a, chain_b, fra, frb, ctla, ctlb, dt, nsub,
                             nsteps, every, step0, outa, outb, worka, workb)


def _unit_stribeck(fr) -> bool:
    """Whether the friction's ws and sigma are 1: (w/ws)^sigma is then w itself."""
    return bool(fr[F_WS] == 1.0 and fr[F_SIGMA] == 1.0)


def _step_loop(drive: int, two: int):
    """The step loop with ``drive`` a constant: the drive's branches in the right-hand side
    fold away, a noticeable part of a two-inertia step; ``two``: the chain has two
    inertias, the register kernel's (the branch is pruned at compile time)."""
    @njit(cache=True, _nrt=False)
    def loop(x, mode, inertia, stiffness, damping, ground, fr, ctl, dt, nsub, nsteps, every,
             step0, out, work):
        stages = None if two else work
        return advance_inline(x, mode, inertia, stiffness, damping, ground, fr, drive, ctl,
                              dt, nsub, nsteps, every, step0, out, work, stages)
    return loop


def _pair_loop(drive: int, unit: int):
    """``_step_loop`` for two cases of two inertias (``advance_pair``); ``unit``: both have
    ws = sigma = 1, compiled in (``_with_unit_stribeck``). The closure holds only ints, so
    that numba's disk cache finds the loop again in the next process."""
    @njit(cache=True, _nrt=False)
    def loop(xa, xb, modes, chain_a, chain_b, fra, frb, ctla, ctlb, dt, nsub, nsteps, every,
             step0, outa, outb, worka, workb):
        fa = _with_unit_stribeck(fra) if unit else fra  # the branch is pruned at compile time
        fb = _with_unit_stribeck(frb) if unit else frb
        _advance_pair(xa, xb, modes, chain_a, chain_b, fa, fb, drive, ctla, ctlb, dt, nsub,
                      nsteps, every, step0, outa, outb, worka, workb)
    return loop


@njit(cache=True, _nrt=False, inline="always")
def _with_unit_stribeck(fr):
    """The friction vector with ws and sigma as the constants 1.0 (a tuple): compiled in, the
    Stribeck curve's division by ws and its power call (and the register spills around
    that call) fold away, with the same bits, since w/1.0 and w^1.0 are w."""
    return fr[F_STATIC], fr[F_COULOMB], 1.0, 1.0, fr[F_FLAT]


_STEP_LOOPS = tuple((_step_loop(code, 0), _step_loop(code, 1))
                    for code in range(len(DRIVE_MODES)))
_PAIR_LOOPS = tuple((_pair_loop(code, 0), _pair_loop(code, 1))
                    for code in range(len(DRIVE_MODES)))


@njit(cache=True, _nrt=False, inline="always")
def _step_start(x, mode, stiffness, damping, n, static, drive, ctl):
    """Start of a step: the ideal drive's speed jump to its setpoint, and a stuck bit's
    release when the string's torque exceeds this step's Ma (a command can lower Ma between
    steps); returns the mode."""
    ctl[C_JUMP] = 0.0
    if drive == IDEAL_SPEED:
        ctl[C_JUMP] = ctl[C_SPEED] - x[n]
        x[n] = ctl[C_SPEED]
    if mode == 0 and mode_ended(_event(x, mode, stiffness, damping, n, static), mode):
        mode = _next_mode(x, mode, stiffness, damping, n, static)
    return mode


@njit(cache=True, _nrt=False, inline="always")
def _accept(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, stages, trial,
            probe):
    """End of a substep of length ``h`` whose trial RK4 step from ``x`` is in ``trial``:
    take it into ``x``, or if the mode ended inside it, locate the events
    (``_substep_events``); returns the mode."""
    f1 = _event(trial, mode, stiffness, damping, inertia.shape[0], fr[F_STATIC])
    if mode_ended(f1, mode):
        return _substep_events(x, h, f1, mode, inertia, stiffness, damping, ground, fr,
                               drive, ctl, stages, trial, probe)
    copy_vector(trial, x)
    return mode


@njit(cache=True, _nrt=False)
def _substep_events(x, h, f1, mode, inertia, stiffness, damping, ground, fr, drive, ctl,
                    stages, trial, probe):
    """The substep of length ``h`` from ``x`` whose trial step (``trial``, event value
    ``f1``) ended the mode: up to MAX_EVENTS_PER_SUBSTEP times, locate the event, switch
    the mode there and integrate the rest of the substep in the new one; returns the mode."""
    n = inertia.shape[0]
    static = fr[F_STATIC]
    remaining = h
    for _ in range(MAX_EVENTS_PER_SUBSTEP):
        f0 = _event(x, mode, stiffness, damping, n, static)
        if mode_ended(f0, mode) or f0 == 0.0:
            # The mode cannot even start here: decide again from this state.
            mode = _next_mode(x, mode, stiffness, damping, n, static)
        else:
            theta = _locate(x, remaining, f0, f1, mode, inertia, stiffness, damping, ground,
                            fr, drive, ctl, stages, trial, probe)
            copy_vector(trial, x)
            mode = _next_mode(x, mode, stiffness, damping, n, static)
            remaining *= 1.0 - theta
            if not remaining > 0.0:
                return mode
        _event_substep(x, remaining, mode, inertia, stiffness, damping, ground, fr, drive,
                       ctl, stages, trial)
        f1 = _event(trial, mode, stiffness, damping, n, static)
        if not mode_ended(f1, mode):
            break
    copy_vector(trial, x)
    return mode


@njit(cache=True, _nrt=False, inline="always")
def advance_inline(x, mode, inertia, stiffness, damping, ground, fr, drive, ctl, dt, nsub,
                   nsteps, every, step0, out, work, stages):
    """``advance``'s step loop, inlined into the compiled loops that call it (this
    module's step loops, ``vector.advance_many``'s loop over rigs); ``stages``: ``work``,
    or None for two inertias (``_substep``)."""
    n = inertia.shape[0]
    h = dt / nsub
    trial, probe = work[5], work[6]
    static = fr[F_STATIC]
    row = 0
    left = every - step0 % every  # steps until the next row (no division in the loop)
    for s in range(nsteps):
        mode = _step_start(x, mode, stiffness, damping, n, static, drive, ctl)
        for _ in range(nsub):
            _substep(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl, stages,
                     trial)
            mode = _accept(x, h, mode, inertia, stiffness, damping, ground, fr, drive, ctl,
                           stages, trial, probe)
        left -= 1
        if left == 0:
            write_outputs(x, mode, (step0 + s + 1) * dt, inertia, stiffness, damping, ground,
                          fr, drive + 0, ctl, dt, out[row])
            row += 1
            left = every
    return mode


@njit(cache=True, _nrt=False, inline="always")
def _advance_pair(xa, xb, modes, chain_a, chain_b, fra, frb, drive, ctla, ctlb, dt, nsub,
                  nsteps, every, step0, outa, outb, worka, workb):
    """``advance_inline`` of two two-inertia cases, their RK4 steps interleaved
    (``_rk4_two_pair``); inlined into ``_pair_loop``'s compiled functions."""
    ia, sa, da, ga = chain_a
    ib, sb, db, gb = chain_b
    scalars_a = _chain_two(ia, sa, da, ga)
    scalars_b = _chain_two(ib, sb, db, gb)
    h = dt / nsub
    ta, pa, tb, pb = worka[5], worka[6], workb[5], workb[6]
    ma, mb = modes[0], modes[1]
    row = 0
    left = every - step0 % every
    for s in range(nsteps):
        ma = _step_start(xa, ma, sa, da, ia.shape[0], fra[F_STATIC], drive, ctla)
        mb = _step_start(xb, mb, sb, db, ib.shape[0], frb[F_STATIC], drive, ctlb)
        for _ in range(nsub):
            _rk4_two_pair(xa, xb, h, ma, mb, scalars_a, scalars_b, fra, frb, drive, ctla,
                          ctlb, ta, tb)
            ma = _accept(xa, h, ma, ia, sa, da, ga, fra, drive, ctla, None, ta, pa)
            mb = _accept(xb, h, mb, ib, sb, db, gb, frb, drive, ctlb, None, tb, pb)
        left -= 1
        if left == 0:
            time = (step0 + s + 1) * dt
            write_outputs(xa, ma, time, ia, sa, da, ga, fra, drive + 0, ctla, dt, outa[row])
            write_outputs(xb, mb, time, ib, sb, db, gb, frb, drive + 0, ctlb, dt, outb[row])
            row += 1
            left = every
    modes[0] = ma
    modes[1] = mb


def substeps(dt: float, spectral_radius: float) -> int:
    """RK4 substeps per step so that h·|lambda|max <= MAX_H_LAMBDA (stable, accurate)."""
    return max(1, math.ceil(dt * spectral_radius / MAX_H_LAMBDA))
