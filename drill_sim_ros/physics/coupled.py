"""Axial-torsional integrator (``axial.enabled: true``): the torsional chain of
``integrator`` plus axial motion, hoisting and the bit-rock law of ``bitrock``.

State ``x = [phi (N+1), w (N+1), z, u (N+1), v (N+1), y_block, hole_depth]`` (rad, rad/s,
rad, m, m/s, m, m): the first 2N+3 entries are the torsional integrator's, so its
right-hand side is reused with the bit's friction torques set from the current WOB. Two
modes switch at located events: the bit's torsional mode (+1, 0 = stuck, -1; the stuck
limit is the law's static torque at the current WOB) and its contact with the hole bottom
(1 on bottom, 0 off; the contact force is continuous there, the event keeps the kink out of
the RK4 steps). The same fixed step, RK4 substeps and Illinois event location as the
torsional integrator; deterministic.

On a surveyed well (``path``: where the survey block starts in ``ax``, None without a
survey) each node's along-hole weight and its span's geometry come from
``survey.path_geometry`` at the start of each step, into ``gravity`` and the survey block's
scratch area, and its contact force from ``survey.path_contact`` at every call, into
``normal``: the nodes move a millimetre or less along the path within a 1 ms step, while the
axial force that presses them to the wall changes at the axial waves' rate. Without a survey
those arrays hold the constant-inclination well's values. The branch on ``path is None``
folds away as the loop compiles, so the loop without a survey holds none of the survey's
code.

With regenerative cutting (``bit.regenerative``, module ``regenerative``) the same loop
takes the bit's forces from the cut surface, ``surface = (surf, rg)`` (its nodes and its
vector), and sweeps it after each step; without the delay ``surface`` is None. The loop is
compiled once for each, and the branches on ``surface is None`` fold away as it is, so the
loop without the delay is the law above alone.

With hydraulics (``hyd``: the vector of ``hydraulics``, None without them) the state gains
the mud motor's rotor angle relative to its housing and the standpipe pressure, ``modes``
the rotor's mode (turning or stalled, a located event like the bit's stick), and each step
starts with the pumps' rate-limited flow (``hydraulics``, ``motor``). Without them the
branches on ``hyd is None`` fold away as the loop compiles.
"""

from __future__ import annotations

import math

from numba import njit

from . import regenerative as regen
from .bitrock import DETOURNAY, cutting, drag_torque
from .hydraulics import H_KV, H_LEAK, H_MOTOR, H_QPUMP, flow_for_pressure, pump_step
from .integrator import (
    C_JUMP,
    C_SPEED,
    COLUMN,
    F_COULOMB,
    F_FLAT,
    F_STATIC,
    IDEAL_SPEED,
    MAX_EVENTS_PER_SUBSTEP,
    MAX_H_LAMBDA,
    N_OUT,
    THETA_TOLERANCE,
    bit_load,
    copy_vector,
    illinois_bracket,
    illinois_point,
    mode_ended,
    torsion_rhs,
    write_outputs,
)
from .motor import (
    STALLED,
    TURNING,
    pressure_for_torque,
    restart_torque,
    rotor_speed,
    stall_torque,
)
from .survey import path_contact, path_geometry

#: Columns after OUTPUT_FIELDS in an axial row, SI units (N, m, m/s; ``on_bottom`` 1.0/0.0).
AXIAL_FIELDS = (
    "hook_load", "block_position", "block_speed", "bit_depth", "hole_depth", "wob", "rop",
    "depth_of_cut", "on_bottom", "bit_axial_speed",
)
N_AXIAL_OUT = N_OUT + len(AXIAL_FIELDS)
#: Columns after AXIAL_FIELDS with hydraulics (m³/s, Pa, Pa, rad/s, rad, N·m): the pumps'
#: flow, the standpipe pressure, the motor's differential pressure, its rotor's speed and
#: angle relative to the housing and the torque on the rotor (0 without a motor).
HYDRAULIC_FIELDS = ("flow_rate", "standpipe_pressure", "differential_pressure", "motor_speed",
                    "motor_angle", "rotor_torque")
N_HYDRAULIC_OUT = N_AXIAL_OUT + len(HYDRAULIC_FIELDS)
#: Column of every field in a row with axial dynamics (COLUMN, then AXIAL_FIELDS) and in
#: one with hydraulics (then HYDRAULIC_FIELDS).
AXIAL_COLUMN = {**COLUMN, **{name: N_OUT + i for i, name in enumerate(AXIAL_FIELDS)}}
HYDRAULIC_COLUMN = {**AXIAL_COLUMN,
                    **{name: N_AXIAL_OUT + i for i, name in enumerate(HYDRAULIC_FIELDS)}}

# Layout of the ``ax`` vector (hoist, well, bit and the block-speed command).
# A_RATE_T, A_RATE_A: the substep count's torsional and axial rates without the wall
# friction (config.RigConfig.path_rates), read on a surveyed well only.
(A_LINE, A_MUW, A_VREG, A_KC, A_RADIUS, A_ENERGY, A_RATIO, A_WF, A_MUG, A_MODEL, A_MUS_R,
 A_MUC_R, A_OFFSET, A_VBLOCK, A_RATE_T, A_RATE_A) = range(16)
N_AX = 16  # a surveyed well's block (survey.StringOnPath.pack) follows in ax[N_AX:]
#: Factor on the change of a node's contact speed over a step, taken from its acceleration
#: at the step's start, in the surveyed well's substep count (``path_substeps``).
SPEED_MARGIN = 4.0
TORSION, CONTACT = 0, 1  # indices in the ``modes`` array and event numbers
# With hydraulics (``hyd``: the vector of ``hydraulics``, None without them) the state gains
# the rotor's angle relative to the housing and the standpipe pressure after the axial
# entries, and ``modes`` the rotor's mode (``motor.TURNING`` or ``STALLED``), event MOTOR.
MOTOR = 2
_FRICTION_COL, _BIT_TORQUE_COL = COLUMN["friction_torque"], COLUMN["bit_torque"]


@njit(cache=True, _nrt=False, inline="always")
def _wob(x, contact, n, ax):
    """Bit-rock axial force (N): k_c times the indentation, on bottom only."""
    if contact == 0:
        return 0.0
    return max(ax[A_KC] * (x[3 * n] + ax[A_OFFSET] - x[4 * n + 2]), 0.0)


@njit(cache=True, _nrt=False, inline="always")
def _bit_torques(wob, fr, ax):
    """Set the bit's (static, sliding) torque limits in ``fr`` for WOB ``wob`` (N). They
    change with every step, so the Stribeck exponential is always evaluated."""
    fr[F_FLAT] = math.inf
    if ax[A_MODEL] == DETOURNAY:
        t = drag_torque(wob, ax[A_RADIUS], ax[A_RATIO], ax[A_WF], ax[A_MUG])
        fr[F_STATIC] = t
        fr[F_COULOMB] = t
    else:
        fr[F_STATIC] = ax[A_MUS_R] * wob
        fr[F_COULOMB] = ax[A_MUC_R] * wob


@njit(cache=True, _nrt=False, inline="always")
def _rop(wob, omega, mode, ax):
    """Rate of penetration (m/s): d(W) omega/(2 pi) while the bit turns forward."""
    if mode != 1 or wob <= 0.0:
        return 0.0
    return cutting(wob, ax[A_RADIUS], ax[A_ENERGY], ax[A_RATIO], ax[A_WF]) * omega \
        / (2.0 * math.pi)


# Without the delay ``surface`` is None; numba compiles the functions below once per type of
# it and drops the branch not taken as it compiles, so the loop without the delay holds none
# of the delay's code.


@njit(cache=True, _nrt=False, inline="always")
def _indentation(x, n, ax, surface):
    """The bit's indentation into the rock ahead of it, m (negative above it): below the hole
    bottom, or with the delay below the surface the blades ahead left."""
    if surface is None:
        return x[3 * n] + ax[A_OFFSET] - x[4 * n + 2]
    surf, rg = surface
    return regen.indentation(x[3 * n] + ax[A_OFFSET], x[n - 1], surf, rg)


@njit(cache=True, _nrt=False, inline="always")
def _cut(x, contact, n, ax, surface):
    """(W, T, d) against the cut surface (``regenerative.bit_forces``)."""
    _, rg = surface
    return regen.bit_forces(_indentation(x, n, ax, surface), contact, ax[A_RADIUS], ax[A_KC],
                            ax[A_WF], ax[A_RATIO], ax[A_ENERGY], ax[A_MUG], rg)


@njit(cache=True, _nrt=False, inline="always")
def _loads(x, contact, n, fr, ax, surface):
    """The WOB (N) at ``x``; sets the bit's torque limits in ``fr``."""
    if surface is None:
        w = _wob(x, contact, n, ax)
        _bit_torques(w, fr, ax)
        return w
    w, t, _ = _cut(x, contact, n, ax, surface)
    fr[F_FLAT] = math.inf
    fr[F_STATIC] = t
    fr[F_COULOMB] = t
    return w


@njit(cache=True, _nrt=False, inline="always")
def _hole_rate(w, omega, mode, ax, surface):
    """d(hole depth)/dt: the ROP, or 0.0 with the delay (the sweep deepens the hole)."""
    if surface is None:
        return _rop(w, omega, mode, ax)
    return 0.0


@njit(cache=True, _nrt=False, inline="always")
def _cutting(x, w, modes, n, ax, surface):
    """(ROP (m/s), depth of cut per revolution (m)) for an output row at WOB ``w``."""
    omega = x[2 * n - 1]
    if surface is None:
        rop = _rop(w, omega, modes[TORSION], ax)
        return rop, 2.0 * math.pi * rop / omega if rop > 0.0 else 0.0
    _, _, d = _cut(x, modes[CONTACT], n, ax, surface)
    forward = modes[TORSION] == 1 and d > 0.0 and omega > 0.0
    return d * omega / regen.TWO_PI if forward else 0.0, d


@njit(cache=True, _nrt=False, inline="always")
def _sweep(phi0, u0, x, n, ax, surface):
    """After a step from bit angle ``phi0`` (rad) and depth ``u0`` (m): with the delay the
    surface's sweep (``regenerative.sweep``), else nothing."""
    if surface is not None:
        surf, rg = surface
        regen.sweep(phi0, u0, x[n - 1], x[3 * n] + ax[A_OFFSET], surf, rg, x, n)


# Hydraulics and the mud motor (modules ``hydraulics`` and ``motor``). Without them ``hyd``
# is None and, as for ``surface``, the branches below fold away as the loop compiles.


@njit(cache=True, _nrt=False, inline="always")
def _n_events(hyd):
    """Events the loop watches: torsion and contact, and the rotor's stall with hydraulics."""
    if hyd is None:
        return 2
    return 3


@njit(cache=True, _nrt=False, inline="always")
def _twist(x, stiffness, n):
    """The rotor's share of the last element's torque, k theta_r (N·m)."""
    return stiffness[n - 2] * x[4 * n + 3]


@njit(cache=True, _nrt=False, inline="always")
def _bit_load(x, stiffness, damping, n, hyd):
    """``bit_load`` with the rotor's twist in the last element (with hydraulics)."""
    if hyd is None:
        return bit_load(x, stiffness, damping, n)
    return bit_load(x, stiffness, damping, n) + _twist(x, stiffness, n)


@njit(cache=True, _nrt=False, inline="always")
def _circulation(x, modes, n, stiffness, hyd):
    """(dP_m (Pa), Q (m³/s), omega_r (rad/s)): the motor's differential pressure, the flow
    out of the bore and the rotor speed at ``x`` (``motor``; dP_m = omega_r = 0 without a
    motor, dP_m = Q/L and omega_r = 0 with the rotor stalled)."""
    p = x[4 * n + 4]
    if hyd[H_MOTOR] == 0.0:
        return 0.0, flow_for_pressure(p, 0.0, hyd), 0.0
    if modes[MOTOR] == STALLED:
        slope = 1.0 / hyd[H_LEAK]
        q = flow_for_pressure(p, slope, hyd)
        return q * slope, q, 0.0
    tau = stiffness[n - 2] * (x[n - 2] - x[n - 1]) + _twist(x, stiffness, n)
    dp = pressure_for_torque(tau, hyd)
    q = flow_for_pressure(p - dp, 0.0, hyd)
    return dp, q, rotor_speed(q, dp, hyd)


@njit(cache=True, _nrt=False, inline="always")
def _hydraulic_rhs(x, modes, n, inertia, stiffness, hyd, dx):
    """With hydraulics: the rotor's twist on the housing (the reactive torque) and on the
    bit, d(theta_r)/dt = omega_r and dP/dt = (K/V)(Q_p - Q)."""
    if hyd is not None:
        twist = _twist(x, stiffness, n)
        dx[2 * n - 2] -= twist / inertia[n - 2]
        if modes[TORSION] != 0:
            dx[2 * n - 1] += twist / inertia[n - 1]
        _, q, speed = _circulation(x, modes, n, stiffness, hyd)
        dx[4 * n + 3] = speed
        dx[4 * n + 4] = hyd[H_KV] * (hyd[H_QPUMP] - q)


@njit(cache=True, _nrt=False, inline="always")
def _stall_event(x, modes, stiffness, n, hyd):
    """The rotor's event function, > 0 inside its mode: turning, T_max - tau_b; stalled,
    tau_b - the restart torque while the pumps run (-1 with them stopped: the rotor is
    released)."""
    if hyd is None:
        return 1.0
    if hyd[H_MOTOR] == 0.0:
        return 1.0
    tau = stiffness[n - 2] * (x[n - 2] - x[n - 1]) + _twist(x, stiffness, n)
    if modes[MOTOR] == TURNING:
        return stall_torque(hyd) - tau
    if hyd[H_QPUMP] <= 0.0:
        return -1.0
    return tau - restart_torque(hyd)


@njit(cache=True, _nrt=False, inline="always")
def _pumps(hyd, dt):
    """At a step's start: the pumps' flow follows its command (``hydraulics.pump_step``)."""
    if hyd is not None:
        pump_step(hyd, dt)


@njit(cache=True, _nrt=False, inline="always")
def _write_hydraulics(x, modes, n, stiffness, hyd, row):
    """With hydraulics: the rotor's twist in the bit's torques and HYDRAULIC_FIELDS."""
    if hyd is not None:
        twist = _twist(x, stiffness, n)
        if modes[TORSION] == 0:
            row[_FRICTION_COL] += twist  # a stuck bit holds the element's whole torque
        else:
            row[_BIT_TORQUE_COL] += twist
        dp, _, speed = _circulation(x, modes, n, stiffness, hyd)
        k = N_AXIAL_OUT
        row[k] = hyd[H_QPUMP]
        row[k + 1] = x[4 * n + 4]
        row[k + 2] = dp
        row[k + 3] = speed
        row[k + 4] = x[4 * n + 3]
        row[k + 5] = 0.0 if hyd[H_MOTOR] == 0.0 else \
            stiffness[n - 2] * (x[n - 2] - x[n - 1]) + twist


@njit(cache=True, _nrt=False, inline="always")
def _rhs_coupled(x, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass, kax,
                 cax, gravity, normal, radius, ax, surface, path, hyd, dx):
    """dx/dt: torsion (integrator.torsion_rhs), wall friction, axial chain, block and hole (with
    the delay the hole changes at whole steps, ``regenerative.sweep``), and with hydraulics
    the rotor and the standpipe pressure."""
    n = inertia.shape[0]
    mode = modes[TORSION]
    w = _loads(x, modes[CONTACT], n, fr, ax, surface)
    torsion_rhs(x, x[2 * n - 1], mode, inertia, stiffness, damping, ground, fr, drive, ctl, dx)
    u, v = 2 * n + 1, 3 * n + 1
    mu = ax[A_MUW]
    vreg2 = ax[A_VREG] * ax[A_VREG]
    prev = ax[A_LINE] * (x[u] - x[4 * n + 1])  # line tension pulls the top node up
    if path is not None:  # a surveyed well: the contact on the step's span geometry
        path_contact(x, n, kax, cax, prev, ax, path, normal)
    for i in range(n):
        tension = 0.0
        if i < n - 1:
            tension = kax[i] * (x[u + i + 1] - x[u + i]) + cax[i] * (x[v + i + 1] - x[v + i])
        force = gravity[i] - prev + tension
        if mu > 0.0 and normal[i] > 0.0:
            tangential = radius[i] * x[n + i]
            scale = mu * normal[i] / math.sqrt(x[v + i] * x[v + i] + tangential * tangential
                                               + vreg2)
            force -= scale * x[v + i]
            if not (i == n - 1 and mode == 0):
                dx[n + i] -= scale * tangential * radius[i] / inertia[i]
        dx[u + i] = x[v + i]
        dx[v + i] = force / mass[i]
        prev = tension
    dx[v + n - 1] -= w / mass[n - 1]
    dx[4 * n + 1] = ax[A_VBLOCK]
    dx[4 * n + 2] = _hole_rate(w, x[2 * n - 1], mode, ax, surface)
    _hydraulic_rhs(x, modes, n, inertia, stiffness, hyd, dx)


@njit(cache=True, _nrt=False, inline="always")
def _stages(x, h, first, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass,
            kax, cax, gravity, normal, radius, ax, surface, path, hyd, work, out):
    """RK4 from ``x`` into ``out``, stage ``first`` onwards: 0, or 1 with k1 = dx/dt at
    ``x`` already in ``work[0]`` (k_i in ``work[i - 1]``, ``work[4]`` the stage's state).

    The stages are a loop around one ``_rhs_coupled``: numba's IR inlining processes the
    right-hand side again at every call site, and four sites made the axial kernels'
    compile about four times as long. x + (h/2) k and x + h k are the same operations, in
    the same order, as written out stage by stage."""
    m = x.shape[0]
    tmp = work[4]
    for stage in range(first, 4):
        at = x
        if stage > 0:
            f = h if stage == 3 else 0.5 * h
            k = work[stage - 1]
            for j in range(m):
                tmp[j] = x[j] + f * k[j]
            at = tmp
        _rhs_coupled(at, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass,
                     kax, cax, gravity, normal, radius, ax, surface, path, hyd, work[stage])
    k1, k2, k3, k4 = work[0], work[1], work[2], work[3]
    for j in range(m):
        out[j] = x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@njit(cache=True, _nrt=False)
def _rk4(x, h, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass, kax, cax,
         gravity, normal, radius, ax, surface, path, hyd, work, out):
    """One classical RK4 step of length ``h`` from ``x`` into ``out`` (work: 5 rows)."""
    _stages(x, h, 0, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass, kax,
            cax, gravity, normal, radius, ax, surface, path, hyd, work, out)


@njit(cache=True, _nrt=False)
def path_substeps(x, k, n, inertia, mass, normal, radius, ax, dt, nsub):
    """RK4 substeps for the step from ``x`` on a surveyed well, ``k`` = dx/dt at ``x`` (which
    left the nodes' contact forces in ``normal``): h |lambda| <= MAX_H_LAMBDA for the rates
    without the wall friction (``ax[A_RATE_T]``, ``ax[A_RATE_A]``) plus the wall friction's
    viscous rates mu_w N_i/(m_i s_i) and mu_w N_i r_i²/(J_i s_i) at the slowest contact speed
    node i can reach within the step, s_i² = max(0, |c_i| - SPEED_MARGIN dt |dc_i/dt|)² +
    v_reg²; never more than ``nsub``, the count at the slowest contact speed (0)."""
    v = 3 * n + 1
    mu = ax[A_MUW]
    vreg2 = ax[A_VREG] * ax[A_VREG]
    wall_a = wall_t = 0.0
    if mu > 0.0:
        for i in range(n):
            if normal[i] > 0.0:
                r = radius[i]
                tangential = r * x[n + i]
                speed = math.sqrt(x[v + i] * x[v + i] + tangential * tangential)
                spin = r * k[n + i]
                change = SPEED_MARGIN * dt * math.sqrt(k[v + i] * k[v + i] + spin * spin)
                low = max(0.0, speed - change)
                scale = mu * normal[i] / math.sqrt(low * low + vreg2)
                wall_a = max(wall_a, scale / mass[i])
                wall_t = max(wall_t, scale * r * r / inertia[i])
    need = dt * max(ax[A_RATE_T] + wall_t, ax[A_RATE_A] + wall_a) / MAX_H_LAMBDA
    if not need < nsub:  # also a rate that is not finite
        return nsub
    return max(1, math.ceil(need))


@njit(cache=True, _nrt=False)
def _event(x, which, modes, stiffness, damping, fr, ax, surface, hyd, n):
    """Event ``which``'s function: > 0 inside its mode (the contact's: > 0 or = 0)."""
    if which == MOTOR:
        return _stall_event(x, modes, stiffness, n, hyd)
    if which == CONTACT:
        gap = _indentation(x, n, ax, surface)
        return gap if modes[CONTACT] == 1 else -gap
    mode = modes[TORSION]
    if mode != 0:
        return mode * x[2 * n - 1]
    _loads(x, modes[CONTACT], n, fr, ax, surface)
    return fr[F_STATIC] - abs(_bit_load(x, stiffness, damping, n, hyd))


@njit(cache=True, _nrt=False)
def _over(ev, which, modes):
    """Whether event value ``ev`` means the mode has ended."""
    if which != TORSION:
        return ev < 0.0
    return mode_ended(ev, modes[TORSION])


@njit(cache=True, _nrt=False)
def _switch(x, which, modes, stiffness, damping, fr, ax, surface, hyd, n):
    """Mode after event ``which`` at state ``x`` (a stopping bit's speed becomes 0.0)."""
    if which == MOTOR:
        modes[MOTOR] = STALLED if modes[MOTOR] == TURNING else TURNING
        return
    if which == CONTACT:
        modes[CONTACT] = 1 - modes[CONTACT]
        return
    mode = modes[TORSION]
    if mode != 0:
        x[2 * n - 1] = 0.0
    _loads(x, modes[CONTACT], n, fr, ax, surface)
    load = _bit_load(x, stiffness, damping, n, hyd)
    if mode != 0 and abs(load) <= fr[F_STATIC]:
        modes[TORSION] = 0
    elif load != 0.0:
        modes[TORSION] = 1 if load > 0.0 else -1
    else:  # a free bit (no WOB, no stuck limit) under no torque yet: the torque grows the
        # way the node above it turns (stays stuck if that one is still too)
        above = x[2 * n - 2]
        modes[TORSION] = 1 if above > 0.0 else (-1 if above < 0.0 else 0)


@njit(cache=True, _nrt=False)
def _locate(x, h, which, f0, f1, modes, inertia, stiffness, damping, ground, fr, drive, ctl,
            mass, kax, cax, gravity, normal, radius, ax, surface, path, hyd, work, trial,
            probe):
    """Event ``which``'s time as a fraction of ``h`` (Illinois); ``trial`` gets the state
    just past it."""
    n = inertia.shape[0]
    lo, flo, hi, fhi = 0.0, f0, 1.0, f1
    side = 0
    while hi - lo > THETA_TOLERANCE:
        theta = illinois_point(lo, flo, hi, fhi)
        _rk4(x, theta * h, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass,
             kax, cax, gravity, normal, radius, ax, surface, path, hyd, work, probe)
        f = _event(probe, which, modes, stiffness, damping, fr, ax, surface, hyd, n)
        ended = _over(f, which, modes)
        if ended:
            copy_vector(probe, trial)
        lo, flo, hi, fhi, side = illinois_bracket(theta, f, ended, lo, flo, hi, fhi, side)
        if ended and f == 0.0:
            break
    return hi


@njit(cache=True, _nrt=False)
def write_axial(x, modes, time, inertia, stiffness, damping, ground, fr, drive, ctl, dt, ax,
                surface, hyd, row):
    """Fill an axial row: OUTPUT_FIELDS (integrator.write_outputs), then AXIAL_FIELDS, and
    with hydraulics HYDRAULIC_FIELDS."""
    n = inertia.shape[0]
    w = _loads(x, modes[CONTACT], n, fr, ax, surface)
    write_outputs(x, modes[TORSION], time, inertia, stiffness, damping, ground, fr, drive, ctl,
                  dt, row)
    rop, cut = _cutting(x, w, modes, n, ax, surface)
    k = N_OUT
    row[k] = ax[A_LINE] * (x[2 * n + 1] - x[4 * n + 1])
    row[k + 1] = x[4 * n + 1]
    row[k + 2] = ax[A_VBLOCK]
    row[k + 3] = x[3 * n] + ax[A_OFFSET]
    row[k + 4] = x[4 * n + 2]
    row[k + 5] = w
    row[k + 6] = rop
    row[k + 7] = cut
    row[k + 8] = float(modes[CONTACT])
    row[k + 9] = x[4 * n]
    _write_hydraulics(x, modes, n, stiffness, hyd, row)


@njit(cache=True, _nrt=False)
def advance_coupled(x, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass, kax,
                    cax, gravity, normal, radius, ax, surface, path, hyd, dt, nsub, nsteps, every,
                    step0, out, work):
    """Integrate ``nsteps`` steps of ``dt`` (commands held); ``modes`` is updated in place.
    A row of ``out`` (N_AXIAL_OUT columns) after each step number that is a multiple of
    ``every``. ``work`` has 9 rows. ``surface``: None, or with the delay the cut surface's
    arrays ``(surf, rg)`` (``regenerative``), updated in place after each step. ``hyd``:
    None, or with hydraulics their vector (the pumps' flow is updated in place)."""
    n = inertia.shape[0]
    count = nsub
    h = dt / nsub
    trial, probe, other = work[5], work[6], work[7]
    row = 0
    for s in range(nsteps):
        ctl[C_JUMP] = 0.0
        if drive == IDEAL_SPEED:
            ctl[C_JUMP] = ctl[C_SPEED] - x[n]
            x[n] = ctl[C_SPEED]
        _pumps(hyd, dt)
        phi0, u0 = x[n - 1], x[3 * n] + ax[A_OFFSET]  # the sweep's start (with the delay)
        for which in range(_n_events(hyd)):  # a command may have ended a mode between steps
            if _over(_event(x, which, modes, stiffness, damping, fr, ax, surface, hyd, n),
                     which, modes):
                _switch(x, which, modes, stiffness, damping, fr, ax, surface, hyd, n)
        fresh = False  # dx/dt at x in work[0]: the first RK4 stage of the step
        if path is not None:  # a surveyed well: the count from the state at the step's start
            path_geometry(x, n, ax, path, A_OFFSET, gravity)
            _rhs_coupled(x, modes, inertia, stiffness, damping, ground, fr, drive, ctl, mass,
                         kax, cax, gravity, normal, radius, ax, surface, path, hyd, work[0])
            count = path_substeps(x, work[0], n, inertia, mass, normal, radius, ax, dt, nsub)
            h = dt / count
            fresh = True
        for _ in range(count):
            remaining = h
            events = 0
            while remaining > 0.0:
                if path is not None and fresh:
                    _stages(x, remaining, 1, modes, inertia, stiffness, damping, ground, fr,
                            drive, ctl, mass, kax, cax, gravity, normal, radius, ax, surface,
                            path, hyd, work, trial)
                else:
                    _rk4(x, remaining, modes, inertia, stiffness, damping, ground, fr, drive,
                         ctl, mass, kax, cax, gravity, normal, radius, ax, surface, path, hyd,
                         work, trial)
                fresh = False
                best, first = 2.0, -1
                if events < MAX_EVENTS_PER_SUBSTEP:
                    for which in range(_n_events(hyd)):
                        f1 = _event(trial, which, modes, stiffness, damping, fr, ax, surface,
                                    hyd, n)
                        if not _over(f1, which, modes):
                            continue
                        f0 = _event(x, which, modes, stiffness, damping, fr, ax, surface, hyd,
                                    n)
                        if _over(f0, which, modes) or f0 == 0.0:
                            best, first = 0.0, which  # the mode cannot even start here
                            break
                        theta = _locate(x, remaining, which, f0, f1, modes, inertia,
                                        stiffness, damping, ground, fr, drive, ctl, mass, kax,
                                        cax, gravity, normal, radius, ax, surface, path, hyd,
                                        work, other, probe)
                        if theta < best:
                            best, first = theta, which
                            copy_vector(other, work[8])
                if first < 0:
                    copy_vector(trial, x)
                    break
                events += 1
                if best > 0.0:
                    copy_vector(work[8], x)
                    remaining *= 1.0 - best
                _switch(x, first, modes, stiffness, damping, fr, ax, surface, hyd, n)
        _sweep(phi0, u0, x, n, ax, surface)
        step = step0 + s + 1
        if step % every == 0:
            write_axial(x, modes, step * dt, inertia, stiffness, damping, ground, fr, drive,
                        ctl, dt, ax, surface, hyd, out[row])
            row += 1
