"""Self-checks of the event-driven reference solver (test/physics/reference.py).

The reference is only worth something if it is right on its own, so these
checks compare it against closed-form results and conservation laws that are
derived here independently, not against the package.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from .reference import (
    mean_period,
    sampled_break_loose_times,
    sampled_peak,
    sampled_stick_fraction,
    simulate_reference,
    stick_runs,
)

MA, M0, WS = 57950.0, 37000.0, 1.0
PAPER = dict(
    inertia=[2900.0, 388.0], stiffness=[432.0], damping=[0.0], ground_damping=[18.0, 18.0],
)
FRICTION = dict(static_torque=MA, coulomb_torque=M0, stribeck_speed=WS)


@pytest.fixture(scope="module")
def paper():
    return simulate_reference(**PAPER, **FRICTION, t_end=60.0, sample_dt=1e-3)


# --------------------------------------------------------------------------
# Closed-form stuck phase
# --------------------------------------------------------------------------


@pytest.mark.parametrize("c", [0.0, 150.0])
def test_stuck_phase_is_exactly_linear_until_static_torque(c):
    """From rest with an ideal drive the twist grows as w_sp t, and the bit breaks
    loose when C w_sp t + c w_sp = Ma."""
    stiff, w_sp = 432.0, 50.0
    r = simulate_reference(
        [2900.0, 388.0], [stiff], [c], [18.0, 18.0], **FRICTION, speed_setpoint=w_sp,
        t_end=4.0, sample_dt=1e-3,
    )
    t_break = (MA - c * w_sp) / (stiff * w_sp)
    first = r.events[0]
    assert first.kind == "break_loose" and first.direction == 1
    assert first.time == pytest.approx(t_break, rel=1e-12)
    before = r.t < t_break
    assert before.sum() > 2000
    assert np.all(r.bit_speed[before] == 0.0)
    assert np.all(r.bit_angle[before] == 0.0)
    assert np.all(r.stuck[before])
    np.testing.assert_allclose(r.phi[before, 0] - r.phi[before, 1], w_sp * r.t[before],
                               rtol=0, atol=1e-10)
    np.testing.assert_allclose(r.friction_torque[before], stiff * w_sp * r.t[before] + c * w_sp,
                               rtol=1e-12, atol=1e-8)
    assert np.all(r.bit_torque[before] == 0.0)
    after = r.t > t_break + 0.01
    assert np.all(r.bit_speed[after] > 0.0)


# --------------------------------------------------------------------------
# Friction-free chains against the matrix exponential
# --------------------------------------------------------------------------


def _linear_chain_matrix(inertia, k, c, g, torque):
    """x = [phi, w, 1]; x' = A x for a free chain with constant motor torque M."""
    inertia, k, c, g = map(np.asarray, (inertia, k, c, g))
    n = inertia.size
    kmat = np.zeros((n, n))
    dmat = np.diag(g.astype(float))
    for i in range(n - 1):
        for (a, b, s) in ((i, i, 1), (i, i + 1, -1), (i + 1, i, -1), (i + 1, i + 1, 1)):
            kmat[a, b] += s * k[i]
            dmat[a, b] += s * c[i]
    amat = np.zeros((2 * n + 1, 2 * n + 1))
    amat[:n, n:2 * n] = np.eye(n)
    amat[n:2 * n, :n] = -kmat / inertia[:, None]
    amat[n:2 * n, n:2 * n] = -dmat / inertia[:, None]
    amat[n, 2 * n] = torque / inertia[0]
    return amat


@pytest.mark.parametrize(
    "inertia,k,c,g,torque,w_init",
    [
        ([2900.0, 388.0], [432.0], [0.0], [18.0, 18.0], -100.0, [0.0, 3.0]),
        ([50.0, 20.0, 35.0], [800.0, 300.0], [12.0, 4.0], [1.0, 0.5, 2.0], 5.0,
         [0.7, -4.0, 1.0]),
    ],
)
def test_friction_free_chain_matches_matrix_exponential(inertia, k, c, g, torque, w_init):
    """With Ma = M0 = 0 the bit never sticks, every w_N = 0 crossing is a
    reversal, and the segmented solution must equal the linear one."""
    r = simulate_reference(
        inertia, k, c, g, static_torque=0.0, coulomb_torque=0.0, stribeck_speed=1.0,
        drive_mode="torque", motor_torque=torque, initial_speed=w_init, t_end=30.0,
        sample_dt=0.01,
    )
    assert len([e for e in r.events if e.kind == "reversal"]) >= 5, "test must cross w_N = 0"
    assert not r.stuck.any()
    n = len(inertia)
    amat = _linear_chain_matrix(inertia, k, c, g, torque)
    x0 = np.concatenate([np.zeros(n), w_init, [1.0]])
    step = expm(amat * 0.01)
    x = x0
    exact = [x0]
    for _ in range(r.t.size - 1):
        x = step @ x
        exact.append(x)
    exact = np.array(exact)
    # cross-check the propagation with one direct exponential at the end
    np.testing.assert_allclose(exact[-1], expm(amat * r.t[-1]) @ x0, rtol=1e-9, atol=1e-9)
    scale_phi = np.max(np.abs(exact[:, :n]))
    scale_w = np.max(np.abs(exact[:, n:2 * n]))
    assert np.max(np.abs(r.phi - exact[:, :n])) < 1e-8 * scale_phi
    assert np.max(np.abs(r.w - exact[:, n:2 * n])) < 1e-8 * scale_w
    assert np.all(r.friction_torque == 0.0)


# --------------------------------------------------------------------------
# Energy balance
# --------------------------------------------------------------------------


def _power_and_energy(r, inertia, k, c, g, times):
    s = r.evaluate(times)
    phi, w = s["phi"], s["w"]
    inertia, k, c, g = map(np.asarray, (inertia, k, c, g))
    dphi, dw = phi[:, :-1] - phi[:, 1:], w[:, :-1] - w[:, 1:]
    energy = 0.5 * (w**2 @ inertia) + 0.5 * (dphi**2 @ k)
    power = (s["motor_torque"] * w[:, 0] - w**2 @ g - dw**2 @ c
             - s["friction_torque"] * w[:, -1])
    return energy, power


def _integrate_power(r, inertia, k, c, g):
    """Gauss-Legendre quadrature of the power on each smooth segment."""
    nodes, weights = np.polynomial.legendre.leggauss(10)
    total = 0.0
    absolute = 0.0
    for seg in r.segments:
        edges = np.linspace(seg.t0, seg.t1, max(2, int(np.ceil((seg.t1 - seg.t0) / 0.02)) + 1))
        a, b = edges[:-1], edges[1:]
        tt = (0.5 * (b - a)[:, None] * nodes[None, :] + 0.5 * (a + b)[:, None]).ravel()
        ww = (0.5 * (b - a)[:, None] * weights[None, :]).ravel()
        # nudge off the segment ends so each node is evaluated in this segment
        tt = np.clip(tt, seg.t0 + 1e-13, seg.t1 - 1e-13)
        _, p = _power_and_energy(r, inertia, k, c, g, tt)
        total += float(ww @ p)
        absolute += float(ww @ np.abs(p))
    return total, absolute


@pytest.mark.parametrize(
    "case",
    [
        dict(**PAPER, drive_mode="ideal_speed", speed_setpoint=50.0),
        dict(**PAPER, drive_mode="torque", motor_torque=38800.0),
        dict(**PAPER, drive_mode="torque", motor_torque=0.0, initial_angle=[0.0, 300.0]),
        dict(inertia=[2900.0, 48.0, 48.0, 148.0], stiffness=[1296.0] * 3,
             damping=[30.0] * 3, ground_damping=[18.0, 2.5, 2.5, 5.5],
             drive_mode="torque", motor_torque=38800.0),
    ],
    ids=["paper-ideal", "torque-stick-slip", "torque-reversal", "chain-torque"],
)
def test_energy_balance(case):
    """E(T) - E(0) equals the integral of motor power minus all dissipation."""
    case = dict(case)
    keys = ("inertia", "stiffness", "damping", "ground_damping")
    inertia, k, c, g = (case.pop(key) for key in keys)
    r = simulate_reference(inertia, k, c, g, **FRICTION, **case, t_end=25.0, sample_dt=0.01)
    kinds = {e.kind for e in r.events}
    assert "break_loose" in kinds or "reversal" in kinds
    if case.get("initial_angle"):
        assert "reversal" in kinds
    work, scale = _integrate_power(r, inertia, k, c, g)
    e, _ = _power_and_energy(r, inertia, k, c, g, np.array([0.0, 25.0]))
    assert abs((e[1] - e[0]) - work) < 1e-7 * scale


# --------------------------------------------------------------------------
# Friction law and net torque in slip
# --------------------------------------------------------------------------


def test_slip_dynamics_follow_stribeck_law(paper):
    """In slip, J_N dw_N/dt = tau_{N-1} - g_N w_N - m_f(w_N) with eq. (5), checked by
    finite differences of the dense solution at many slip instants."""
    seg = next(s for s in paper.segments if s.mode == "slip")
    tt = np.linspace(seg.t0 + 0.05, seg.t1 - 0.05, 200)
    h = 1e-5
    plus, minus, mid = paper.evaluate(tt + h), paper.evaluate(tt - h), paper.evaluate(tt)
    acc = (plus["w"][:, -1] - minus["w"][:, -1]) / (2 * h)
    w2 = mid["w"][:, -1]
    assert np.all(w2 > 0)
    mf = M0 + (MA - M0) * np.exp(-np.abs(w2 / WS))
    twist = mid["phi"][:, 0] - mid["phi"][:, 1]
    expected = (432.0 * twist - 18.0 * w2 - mf) / 388.0
    np.testing.assert_allclose(acc, expected, rtol=0, atol=1e-5)
    np.testing.assert_allclose(mid["friction_torque"], mf, rtol=1e-13)
    np.testing.assert_allclose(mid["bit_torque"], 388.0 * expected, rtol=0, atol=1e-6)


def test_stribeck_exponent_changes_the_friction_curve():
    r1 = simulate_reference(**PAPER, **FRICTION, stribeck_exponent=1.0, t_end=8, sample_dt=1e-3)
    r2 = simulate_reference(**PAPER, **FRICTION, stribeck_exponent=2.0, t_end=8, sample_dt=1e-3)
    slip = ~r2.stuck & (r2.bit_speed > 0.5)
    v = r2.bit_speed[slip]
    np.testing.assert_allclose(
        r2.friction_torque[slip], M0 + (MA - M0) * np.exp(-(v**2)), rtol=1e-13
    )
    assert abs(r1.peak_bit_speed() - r2.peak_bit_speed()) > 1e-3


# --------------------------------------------------------------------------
# The paper's claims, on the reference
# --------------------------------------------------------------------------


def test_paper_case_sticks_and_overshoots(paper):
    runs = stick_runs(paper.t, paper.bit_speed == 0.0)
    long_runs = [b - a for a, b in runs if b - a > 1.0]
    assert len(long_runs) >= 8
    assert paper.peak_bit_speed() > 2 * 50.0
    assert sampled_peak(paper.t, paper.bit_speed, 0, 60) == pytest.approx(
        paper.peak_bit_speed(), rel=1e-8)
    # stuck phases have exactly 0.0 bit speed and a frozen bit angle
    for seg in paper.segments:
        if seg.mode == "stick" and seg.t1 - seg.t0 > 0.1:
            s = paper.evaluate(np.linspace(seg.t0, seg.t1 - 1e-9, 50))
            assert np.all(s["w"][:, -1] == 0.0)
            assert np.ptp(s["phi"][:, -1]) == 0.0
            assert np.all(np.abs(s["friction_torque"]) <= MA)


def test_paper_limit_cycle_is_exactly_periodic(paper):
    """With an ideal drive and N = 1 every break-loose state is identical
    (twist Ma/C, w = 0), so periods and peaks repeat to solver precision."""
    tb = paper.break_loose_times()
    periods = np.diff(tb)
    assert periods.size >= 8
    np.testing.assert_allclose(periods, periods[0], rtol=1e-9)
    peaks = [e.value for e in paper.peaks()]
    np.testing.assert_allclose(peaks, peaks[0], rtol=1e-9)
    assert 0.2 < paper.stick_fraction(20, 60) < 0.4


def test_limit_cycle_recovers_after_disturbance(paper):
    """A strongly perturbed start (bit spinning, string wound) settles onto the
    same limit cycle: same late peak, period and stick fraction."""
    r = simulate_reference(
        **PAPER, **FRICTION, initial_angle=[0.0, -40.0], initial_speed=[50.0, 90.0],
        t_end=60.0, sample_dt=1e-3,
    )
    assert r.events[0].time != pytest.approx(paper.events[0].time, abs=0.1)
    assert r.peak_bit_speed(30, 60) == pytest.approx(paper.peak_bit_speed(30, 60), rel=1e-8)
    assert r.stick_slip_period(25, 60) == pytest.approx(paper.stick_slip_period(25, 60),
                                                        rel=1e-8)


def test_solver_independence(paper):
    """A different integrator (LSODA) gives the same metrics: the result does
    not hinge on DOP853 or its tolerance."""
    r = simulate_reference(**PAPER, **FRICTION, t_end=60.0, sample_dt=1e-3, method="LSODA",
                           rtol=1e-10, atol_angle=1e-8, atol_speed=1e-9)
    assert r.stick_slip_period() == pytest.approx(paper.stick_slip_period(), rel=1e-7)
    assert r.peak_bit_speed() == pytest.approx(paper.peak_bit_speed(), rel=1e-7)
    assert r.stick_fraction(20, 60) == pytest.approx(paper.stick_fraction(20, 60), abs=1e-7)
    np.testing.assert_allclose(r.bit_speed, paper.bit_speed, rtol=0, atol=1e-5)


# --------------------------------------------------------------------------
# Sampled metric helpers
# --------------------------------------------------------------------------


def test_sampled_metrics_agree_with_exact_ones(paper):
    tb_exact = paper.break_loose_times()
    tb = sampled_break_loose_times(paper.t, paper.stuck, paper.friction_torque, MA)
    np.testing.assert_allclose(tb, tb_exact[tb_exact < paper.t[-1]], rtol=0, atol=1e-9)
    coarse = sampled_break_loose_times(paper.t, paper.stuck)
    assert np.all((coarse - tb_exact >= 0) & (coarse - tb_exact <= 1e-3))
    assert mean_period(tb) == pytest.approx(paper.stick_slip_period(), rel=1e-9)
    assert sampled_stick_fraction(paper.t, paper.bit_speed, 20, 60) == pytest.approx(
        paper.stick_fraction(20, 60), abs=2e-4)


def test_pi_speed_drive_with_saturation():
    """A stiff PI loop approaches the ideal drive; a tight torque limit saturates."""
    stiff = simulate_reference(
        **PAPER, **FRICTION, drive_mode="pi_speed", kp=2.0e5, ki=2.0e6, t_end=30.0,
        sample_dt=1e-3,
    )
    ideal = simulate_reference(**PAPER, **FRICTION, t_end=30.0, sample_dt=1e-3)
    assert stiff.stick_slip_period(8, 30) == pytest.approx(ideal.stick_slip_period(8, 30),
                                                           rel=1e-2)
    limited = simulate_reference(
        **PAPER, **FRICTION, drive_mode="pi_speed", kp=2.0e5, ki=2.0e6, torque_limit=7.0e4,
        t_end=30.0, sample_dt=1e-3,
    )
    kinds = [e.kind for e in limited.events]
    assert "saturation" in kinds and "desaturation" in kinds
    assert np.max(np.abs(limited.motor_torque)) <= 7.0e4 + 1e-9
