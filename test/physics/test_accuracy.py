"""Accuracy of the package's fixed-step integrator against the event-driven reference.

The paper case at 1 kHz must match the reference's peak bit speed and
stick-slip period within 0.1 % and its stick fraction within 0.002; a multi-element
chain and a torque-driven top drive are checked against the same reference; and the
paper's claims (the bit sticks, peak > 2x top-drive speed, a periodic limit cycle that
returns to the same amplitude after a disturbance) are asserted on the package output.

The reference (test/physics/reference.py) shares no code with drill_sim_ros. Package
rows are written after each step, at t = k·dt for k >= 1; the reference is sampled on
the same grid including t = 0, hence the ``[1:]`` below.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drill_sim_ros.physics import COLUMN as COL
from drill_sim_ros.physics.config import RigConfig
from drill_sim_ros.physics.model import Commands, RigModel

from .reference import (
    mean_period,
    sampled_break_loose_times,
    sampled_peak,
    sampled_stick_fraction,
    simulate_reference,
    stick_runs,
)

MA, M0, WS = 57950.0, 37000.0, 1.0
W_SP = 50.0
RATE = 1000.0
FRICTION_REF = dict(static_torque=MA, coulomb_torque=M0, stribeck_speed=WS,
                    stribeck_exponent=1.0)
FRICTION_PARAMS = {
    "friction.static_torque": MA, "friction.coulomb_torque": M0,
    "friction.stribeck_speed": WS, "friction.stribeck_exponent": 1.0,
}

PAPER_CHAIN = dict(inertia=[2900.0, 388.0], stiffness=[432.0], damping=[0.0],
                   ground_damping=[18.0, 18.0])
# Six elements with relative and ground damping: the paper's string split so that total
# inertia (388) and total compliance (1/432) are kept, the bit/BHA heavier.
N_EL = 6
MULTI_CHAIN = dict(inertia=[2900.0] + [48.0] * (N_EL - 1) + [148.0],
                   stiffness=[432.0 * N_EL] * N_EL, damping=[30.0] * N_EL,
                   ground_damping=[18.0] + [2.5] * (N_EL - 1) + [5.5])
TORQUE_CMD = 38800.0  # ~ M0 + b·(w_td + w_bit) at 50 rad/s: sustained stick-slip


def _params(chain: dict, rate_hz: float = RATE, **drive) -> dict:
    params = {
        "rate_hz": rate_hz, "string.model": "lumped",
        "string.inertia": chain["inertia"], "string.stiffness": chain["stiffness"],
        "string.damping": chain["damping"], "string.ground_damping": chain["ground_damping"],
        **FRICTION_PARAMS,
    }
    params.update({f"drive.{key}": value for key, value in drive.items()})
    return params


def run_package(chain: dict, t_end: float, rate_hz: float = RATE, angles=None, speeds=None,
                **drive) -> np.ndarray:
    model = RigModel(RigConfig.from_params(_params(chain, rate_hz, **drive)))
    if angles is not None or speeds is not None:
        model.reset(angles=None if angles is None else np.asarray(angles, float),
                    speeds=None if speeds is None else np.asarray(speeds, float))
    return model.run(round(t_end * rate_hz))


def run_reference(chain: dict, t_end: float, sample_dt: float = 1.0 / RATE, **kw):
    return simulate_reference(**chain, **FRICTION_REF, t_end=t_end, sample_dt=sample_dt, **kw)


def col(rows: np.ndarray, name: str) -> np.ndarray:
    return rows[:, COL[name]]


def assert_same_grid(rows, ref):
    np.testing.assert_allclose(col(rows, "time"), ref.t[1:], rtol=0, atol=1e-9)


def assert_same_modes(rows, ref):
    """Every sample is stuck in the package iff it is stuck in the reference, i.e. every
    stick and break-loose event falls in the same step (samples within 1 µs of an exact
    event are exempt). The package's stuck samples have exactly 0.0 bit speed."""
    stuck = col(rows, "stuck") > 0.5
    t = col(rows, "time")
    ev = np.array([e.time for e in ref.events if e.kind != "peak"])
    near = np.zeros(t.size, dtype=bool)
    if ev.size:
        near = np.min(np.abs(t[:, None] - ev[None, :]), axis=1) < 1e-6
    mismatch = (stuck != ref.stuck[1:]) & ~near
    assert not mismatch.any(), f"mode differs at t = {t[mismatch][:5]}"
    assert np.all(col(rows, "bit_speed")[stuck] == 0.0)
    n_slip_starts = np.count_nonzero(stuck[:-1] & ~stuck[1:])
    n_ref = np.count_nonzero((ref.break_loose_times() > t[0]) & (ref.break_loose_times() < t[-1]))
    assert n_slip_starts == n_ref


def max_errors(rows, ref) -> dict[str, float]:
    """Max-norm differences over the whole run (the first row is skipped for the motor
    torque: an ideal drive reports the impulse of its 0 -> 50 rad/s jump there)."""
    pairs = {
        "top_drive_speed": ref.top_drive_speed, "bit_speed": ref.bit_speed,
        "top_drive_angle": ref.top_drive_angle, "bit_angle": ref.bit_angle,
        "string_torque": ref.string_torque, "friction_torque": ref.friction_torque,
        # the package's bit_torque is tau_{N-1} - m_f (the string's torque at the bit
        # minus the friction)
        "bit_torque": ref.bit_external_torque - ref.friction_torque,
        "motor_torque": ref.motor_torque,
    }
    return {name: float(np.max(np.abs(col(rows, name)[1:] - r[2:])))
            for name, r in pairs.items()}


# --------------------------------------------------------------------------------------
# The paper case, 1 kHz
# --------------------------------------------------------------------------------------

T_PAPER = 60.0
WINDOW = (20.0, 60.0)


@pytest.fixture(scope="module")
def paper_ref():
    return run_reference(PAPER_CHAIN, T_PAPER)


@pytest.fixture(scope="module")
def paper_rows():
    return run_package(PAPER_CHAIN, T_PAPER, mode="ideal_speed", speed_setpoint=W_SP)


def _package_break_loose(rows):
    """Break-loose instants from package rows: the friction torque of a stuck bit is the
    string's torque on it, which ramps linearly, so it is extrapolated to Ma."""
    return sampled_break_loose_times(col(rows, "time"), col(rows, "stuck") > 0.5,
                                     col(rows, "friction_torque"), MA)


def test_paper_case_peak_period_and_stick_fraction(paper_rows, paper_ref):
    assert_same_grid(paper_rows, paper_ref)
    t, w = col(paper_rows, "time"), col(paper_rows, "bit_speed")
    lo, hi = WINDOW

    peak = sampled_peak(t, w, lo, hi)
    peak_ref = paper_ref.peak_bit_speed(lo, hi)
    assert abs(peak / peak_ref - 1.0) < 1e-3  # 0.1 % (measured: ~2e-10)

    tb = _package_break_loose(paper_rows)
    tb = tb[(tb >= lo) & (tb <= hi)]
    assert tb.size >= 5
    period, period_ref = mean_period(tb), paper_ref.stick_slip_period(lo, hi)
    assert abs(period / period_ref - 1.0) < 1e-3  # 0.1 % (measured: ~6e-10)
    # without sub-step refinement (break-loose = first slipping row) it must hold too
    coarse = sampled_break_loose_times(t, col(paper_rows, "stuck") > 0.5)
    coarse = coarse[(coarse >= lo) & (coarse <= hi)]
    assert abs(mean_period(coarse) / period_ref - 1.0) < 1e-3

    frac = sampled_stick_fraction(t, w, lo, hi)
    assert abs(frac - paper_ref.stick_fraction(lo, hi)) < 0.002  # 0.2 % of the samples
    flag_frac = float(np.mean(col(paper_rows, "stuck")[(t >= lo) & (t <= hi)]))
    assert flag_frac == frac


def test_paper_case_trajectories_and_events(paper_rows, paper_ref):
    assert_same_modes(paper_rows, paper_ref)
    err = max_errors(paper_rows, paper_ref)
    # measured at 1 kHz: speeds ~3e-6 rad/s, torques ~0.06 N·m
    assert err["top_drive_speed"] == 0.0
    assert err["bit_speed"] < 1e-4
    assert err["bit_angle"] < 1e-4
    for name in ("string_torque", "friction_torque", "bit_torque", "motor_torque"):
        assert err[name] < 1.0, name
    # every break-loose instant, located from the rows, to a microsecond
    tb, tb_ref = _package_break_loose(paper_rows), paper_ref.break_loose_times()
    tb_ref = tb_ref[tb_ref < T_PAPER]
    assert tb.size == tb_ref.size
    np.testing.assert_allclose(tb, tb_ref, rtol=0, atol=1e-6)
    # the first one is analytic: twist w_sp·t reaches Ma/C
    assert tb[0] == pytest.approx(MA / (432.0 * W_SP), abs=1e-9)


# --------------------------------------------------------------------------------------
# The paper's claims on the package output
# --------------------------------------------------------------------------------------


def test_paper_claim_bit_sticks(paper_rows):
    """Phases of exactly 0.0 bit speed, flagged stuck, each over a second long, with the
    friction balancing the string torque within the static limit."""
    t, w = col(paper_rows, "time"), col(paper_rows, "bit_speed")
    stuck = col(paper_rows, "stuck") > 0.5
    np.testing.assert_array_equal(stuck, w == 0.0)
    runs = [b - a for a, b in stick_runs(t, w == 0.0)]
    assert len(runs) >= 9 and min(runs[1:]) > 1.0
    fr, string = col(paper_rows, "friction_torque"), col(paper_rows, "string_torque")
    np.testing.assert_array_equal(fr[stuck], string[stuck])  # N = 1, no relative damping
    assert np.all(np.abs(fr[stuck]) <= MA)
    np.testing.assert_array_equal(col(paper_rows, "bit_torque")[stuck], 0.0)
    assert np.ptp(col(paper_rows, "bit_angle")[(t > 20.0) & (t < 21.0)]) == 0.0


def test_paper_claim_peak_exceeds_twice_top_drive_speed(paper_rows):
    t = col(paper_rows, "time")
    late = t > WINDOW[0]
    top = float(np.mean(col(paper_rows, "top_drive_speed")[late]))
    assert top == W_SP
    assert np.max(col(paper_rows, "bit_speed")[late]) > 2.0 * top


def _cycles(rows):
    """(break-loose times, peak bit speed of each complete cycle)."""
    t, w = col(rows, "time"), col(rows, "bit_speed")
    tb = _package_break_loose(rows)
    peaks = np.array([w[(t >= a) & (t < b)].max() for a, b in itertools.pairwise(tb)])
    return tb, peaks


def test_paper_claim_limit_cycle_is_periodic(paper_rows, paper_ref):
    tb, peaks = _cycles(paper_rows)
    periods = np.diff(tb)
    assert periods.size >= 8
    np.testing.assert_allclose(periods, paper_ref.stick_slip_period(), rtol=1e-6)
    np.testing.assert_allclose(peaks, paper_ref.peak_bit_speed(), rtol=1e-6)


def test_paper_claim_same_cycle_after_a_disturbed_start(paper_rows, paper_ref):
    """Start with the bit spinning at 90 rad/s against a reversed twist: after the
    transient the package is on the same limit cycle (and on the reference's path from
    the same disturbed state)."""
    angles, speeds = [0.0, -40.0], [W_SP, 90.0]
    rows = run_package(PAPER_CHAIN, T_PAPER, mode="ideal_speed", speed_setpoint=W_SP,
                       angles=angles, speeds=speeds)
    ref = run_reference(PAPER_CHAIN, T_PAPER, initial_angle=angles, initial_speed=speeds)
    assert_same_grid(rows, ref)
    assert_same_modes(rows, ref)
    assert max_errors(rows, ref)["bit_speed"] < 1e-4
    tb, peaks = _cycles(rows)
    tb0, _ = _cycles(paper_rows)
    assert abs(tb[0] - tb0[0]) > 0.3  # a genuinely different transient
    late = tb[:-1] > 25.0
    np.testing.assert_allclose(np.diff(tb)[late], paper_ref.stick_slip_period(), rtol=1e-6)
    np.testing.assert_allclose(peaks[late], paper_ref.peak_bit_speed(), rtol=1e-6)


def test_paper_claim_same_cycle_after_a_setpoint_disturbance(paper_rows):
    """A 1 s speed-setpoint pulse to 70 rad/s during a slip changes that cycle; from the
    next break-loose on, frequency and amplitude are those of the undisturbed run."""
    model = RigModel(RigConfig.from_params(_params(PAPER_CHAIN, mode="ideal_speed",
                                                   speed_setpoint=W_SP)))
    rows = np.vstack([
        model.run(30_000),
        model.run(1_000, commands=Commands(speed_setpoint=70.0)),
        model.run(29_000, commands=Commands(speed_setpoint=W_SP)),
    ])
    tb, peaks = _cycles(rows)
    tb0, peaks0 = _cycles(paper_rows)
    disturbed = (tb[:-1] < 31.0) & (tb[1:] > 30.0)
    assert disturbed.sum() == 1
    k = int(np.flatnonzero(disturbed)[0])
    assert abs(peaks[k] / peaks0[k] - 1.0) > 1e-3  # the pulse did change that cycle
    assert np.diff(tb)[k + 1:].size >= 3
    np.testing.assert_allclose(np.diff(tb)[k + 1:], np.diff(tb0)[k], rtol=1e-6)
    np.testing.assert_allclose(peaks[k + 1:], peaks0[k], rtol=1e-6)


# --------------------------------------------------------------------------------------
# Multi-element chain and torque-driven top drive
# --------------------------------------------------------------------------------------

T_CASE = 40.0
CASES = {
    "chain-ideal": (MULTI_CHAIN, dict(mode="ideal_speed", speed_setpoint=W_SP),
                    dict(drive_mode="ideal_speed", speed_setpoint=W_SP)),
    "paper-torque": (PAPER_CHAIN, dict(mode="torque", torque=TORQUE_CMD),
                     dict(drive_mode="torque", motor_torque=TORQUE_CMD)),
    "chain-torque": (MULTI_CHAIN, dict(mode="torque", torque=TORQUE_CMD),
                     dict(drive_mode="torque", motor_torque=TORQUE_CMD)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_against_reference(case):
    """Several stick-slip cycles: same mode on every sample, close trajectories, close
    peaks, stick fraction and period. Measured at 1 kHz: bit speed within 1e-4 rad/s
    (chain) and 3e-6 rad/s (N = 1), torques within 2 N·m."""
    chain, drive_pkg, drive_ref = CASES[case]
    rows = run_package(chain, T_CASE, **drive_pkg)
    ref = run_reference(chain, T_CASE, **drive_ref)
    assert_same_grid(rows, ref)
    assert len(ref.break_loose_times()) >= 5, "the case must keep stick-slipping"
    assert_same_modes(rows, ref)

    err = max_errors(rows, ref)
    assert err["top_drive_speed"] < 1e-3
    assert err["bit_speed"] < 1e-3
    assert err["top_drive_angle"] < 1e-3
    assert err["bit_angle"] < 1e-3
    for name in ("string_torque", "friction_torque", "bit_torque", "motor_torque"):
        assert err[name] < 10.0, name

    t, w = col(rows, "time"), col(rows, "bit_speed")
    assert sampled_peak(t, w, 10, T_CASE) == pytest.approx(ref.peak_bit_speed(10, T_CASE),
                                                           rel=1e-5)
    assert sampled_stick_fraction(t, w, 10, T_CASE) == pytest.approx(
        ref.stick_fraction(10, T_CASE), abs=1e-3)
    tb = sampled_break_loose_times(t, col(rows, "stuck") > 0.5)
    tb_ref = ref.break_loose_times()
    tb_ref = tb_ref[tb_ref < T_CASE]
    # each break-loose lies in the step ending at the first slipping row
    assert np.all((tb - tb_ref >= -1e-9) & (tb - tb_ref <= 1.0 / RATE + 1e-9))
    assert mean_period(tb) == pytest.approx(mean_period(tb_ref), rel=1e-3)


def test_error_converges_at_fourth_order_through_events():
    """Halving the step divides the chain's error by about 16 (RK4). Integrating across
    stick/slip switches without locating them would degrade this to first order."""
    ref = run_reference(MULTI_CHAIN, 20.0, drive_mode="ideal_speed", speed_setpoint=W_SP,
                        rtol=1e-12, atol_angle=1e-10, atol_speed=1e-11)
    assert len(ref.break_loose_times()) >= 3
    errors = []
    for rate in (1000.0, 2000.0):
        rows = run_package(MULTI_CHAIN, 20.0, rate_hz=rate, mode="ideal_speed",
                           speed_setpoint=W_SP)
        rows = rows[int(rate / RATE) - 1::int(rate / RATE)]  # back onto the 1 kHz grid
        assert_same_grid(rows, ref)
        errors.append(float(np.max(np.abs(col(rows, "bit_speed") - ref.bit_speed[1:]))))
    assert errors[0] / errors[1] > 8.0, errors


def test_pi_speed_drive_against_reference():
    """pi_speed with the package's defaults (kp 38000, ki 1e5, limit 1e5, conditional-
    integration anti-windup). The drive starts saturated; the package does not locate
    the desaturation instant inside a step, so the tolerance here is looser (measured:
    speeds within 2.2e-4 rad/s, motor torque within 11 N·m)."""
    rows = run_package(PAPER_CHAIN, T_CASE, mode="pi_speed", speed_setpoint=W_SP)
    ref = run_reference(PAPER_CHAIN, T_CASE, drive_mode="pi_speed", speed_setpoint=W_SP,
                        kp=38000.0, ki=1.0e5, torque_limit=1.0e5, anti_windup=True)
    assert_same_grid(rows, ref)
    assert any(e.kind == "desaturation" for e in ref.events)
    assert_same_modes(rows, ref)
    err = max_errors(rows, ref)
    assert err["top_drive_speed"] < 2e-3
    assert err["bit_speed"] < 2e-3
    assert err["motor_torque"] < 100.0
    t, w = col(rows, "time"), col(rows, "bit_speed")
    assert sampled_peak(t, w, 10, T_CASE) == pytest.approx(ref.peak_bit_speed(10, T_CASE),
                                                           rel=1e-5)
