"""Axial dynamics, hoisting, the well and the Detournay bit law: the claims.

Each claim is checked against a closed form derived here or against the event-driven
reference of ``reference_axial.py`` (which shares no code with drill_sim_ros). Package
rows are written after each step, at t = k·dt for k >= 1; the reference is sampled on the
same grid including t = 0, hence the ``[1:]`` below.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from drill_sim_ros.physics import COLUMN
from drill_sim_ros.physics.config import ConfigError, RigConfig
from drill_sim_ros.physics.model import AXIAL_FIELDS, Commands, RigModel

from .reference import stick_runs
from .reference_axial import simulate_axial_reference

COL = {**COLUMN, **{name: len(COLUMN) + i for i, name in enumerate(AXIAL_FIELDS)}}
G = 9.80665  # standard gravity, m/s²
RATE = 1000.0
DT = 1.0 / RATE


def col(rows: np.ndarray, name: str) -> np.ndarray:
    return rows[:, COL[name]]


# Lumped 2-node rig: the paper's torsion (Table 1) and the package's lumped axial defaults,
# all spelled out so that the reference gets the same numbers without reading the package.
LUMPED = {
    "string.model": "lumped", "string.inertia": [2900.0, 388.0], "string.stiffness": [432.0],
    "string.damping": [0.0], "string.ground_damping": [18.0, 18.0],
    "string.mass": [45600.0, 80150.0], "string.axial_stiffness": [294600.0],
    "string.axial_damping": [6000.0], "string.pipe_outer_diameter": 0.127,
    "string.density": 7800.0, "mud.density": 1200.0, "hoist.line_stiffness": 1.0e7,
    "well.hole_depth": 2929.9, "bit.model": "detournay", "bit.contact_stiffness": 1.0e8,
    "bit.radius": 0.108, "bit.intrinsic_energy": 2.0e8, "bit.cutting_ratio": 0.6,
    "bit.contact_strength": 6.0e7, "bit.wearflat_length": 0.0012,
    "bit.friction_coefficient": 0.6, "bit.geometry_factor": 1.0, "drive.mode": "ideal_speed",
}


def lumped_model(**params) -> RigModel:
    return RigModel(RigConfig.from_params({"axial.enabled": True, **LUMPED, **params}))


def reference_for(params: dict, t_end: float, block_speed: float):
    p = {**LUMPED, **params}
    return simulate_axial_reference(
        inertia=p["string.inertia"], stiffness=p["string.stiffness"][0],
        damping=p["string.damping"][0], ground_damping=p["string.ground_damping"],
        mass=p["string.mass"], axial_stiffness=p["string.axial_stiffness"][0],
        axial_damping=p["string.axial_damping"][0],
        radius=[p["string.pipe_outer_diameter"] / 2.0] * 2,
        line_stiffness=p["hoist.line_stiffness"], contact_stiffness=p["bit.contact_stiffness"],
        bit_radius=p["bit.radius"], intrinsic_energy=p["bit.intrinsic_energy"],
        cutting_ratio=p["bit.cutting_ratio"], contact_strength=p["bit.contact_strength"],
        wearflat_length=p["bit.wearflat_length"], bit_friction=p["bit.friction_coefficient"],
        geometry_factor=p["bit.geometry_factor"], mud_density=p["mud.density"],
        steel_density=p["string.density"], hole_depth=p["well.hole_depth"],
        bit_off_bottom=p["well.bit_off_bottom"], speed_setpoint=p["drive.speed_setpoint"],
        block_speeds=[(0.0, block_speed)], t_end=t_end, sample_dt=DT)


# --------------------------------------------------------------------------------------
# Against the event-driven reference: tag bottom, drill, stick-slip, bit bounce
# --------------------------------------------------------------------------------------

T_REF = 12.0
REF_CASE = {"drive.speed_setpoint": 1.0, "hoist.block_speed": 0.01,
            "well.bit_off_bottom": 0.02}


@pytest.fixture(scope="module")
def ref_pair():
    rows = lumped_model(**REF_CASE).run(round(T_REF * RATE))
    ref = reference_for(REF_CASE, T_REF, REF_CASE["hoist.block_speed"])
    return rows, ref


def _near_event(t: np.ndarray, times: np.ndarray, width: float = 1e-6) -> np.ndarray:
    if times.size == 0:
        return np.zeros(t.size, dtype=bool)
    return np.min(np.abs(t[:, None] - times[None, :]), axis=1) < width


def test_reference_case_exercises_every_event(ref_pair):
    """The run goes off bottom -> tag -> drill -> stick/slip and bounces off bottom."""
    _, ref = ref_pair
    kinds = [e.kind for e in ref.events]
    assert kinds[0] == "tag"
    assert kinds.count("stick") >= 10 and kinds.count("break_loose") >= 10
    assert kinds.count("lift") >= 5
    assert ref.hole_depth[-1] > 5e-4  # drilled at least 0.5 mm


def test_reference_axial_chain_matches_matrix_exponential():
    """Self-check of the reference: off bottom, no rotation, no wall friction, the axial
    chain is linear; a block lowered at 0.05 m/s from the hanging state must follow
    x(t) = expm(A t) x(0), x = [u_0, u_1, v_0, v_1, y_block, 1]."""
    p = {**LUMPED, "well.bit_off_bottom": 100.0, "drive.speed_setpoint": 0.0}
    ref = reference_for(p, 5.0, 0.05)
    assert all(e.kind == "block" for e in ref.events) and ref.stuck.all()
    m0, m1 = p["string.mass"]
    k, c, kl = p["string.axial_stiffness"][0], p["string.axial_damping"][0], 1.0e7
    grav = np.array([m0, m1]) * G * (1.0 - 1200.0 / 7800.0)
    a = np.zeros((6, 6))
    a[0, 2] = a[1, 3] = 1.0
    a[2, [0, 1, 2, 3, 4, 5]] = [-(kl + k) / m0, k / m0, -c / m0, c / m0, kl / m0, grav[0] / m0]
    a[3, [0, 1, 2, 3, 5]] = [k / m1, -k / m1, c / m1, -c / m1, grav[1] / m1]
    a[4, 5] = 0.05
    u0 = grav.sum() / kl
    x0 = np.array([u0, u0 + grav[1] / k, 0.0, 0.0, 0.0, 1.0])
    exact = np.array([expm(a * t) @ x0 for t in ref.t[::50]])
    np.testing.assert_allclose(ref.hook_load[::50], kl * (exact[:, 0] - exact[:, 4]),
                               rtol=0, atol=1e-4)
    np.testing.assert_allclose(ref.bit_axial_speed[::50], exact[:, 3], rtol=0, atol=1e-10)
    assert np.ptp(ref.hook_load) > 1e3  # the block step does excite the chain


def test_against_reference_trajectories(ref_pair):
    """Bit speed, hook load, WOB, bit torque, hole and bit depth over 12 s at 1 kHz.
    Measured: bit speed 3.5e-5 rad/s, hook load 0.033 N (of 1.05e6), WOB 1.9 N (of 1e5),
    friction torque 0.17 N·m, hole depth 3e-9 m, bit depth 2e-8 m, ROP 4e-8 m/s."""
    rows, ref = ref_pair
    hole0 = LUMPED["well.hole_depth"]
    np.testing.assert_allclose(col(rows, "time"), ref.t[1:], rtol=0, atol=1e-9)
    err = {
        "bit_speed": col(rows, "bit_speed") - ref.bit_speed[1:],
        "hook_load": col(rows, "hook_load") - ref.hook_load[1:],
        "wob": col(rows, "wob") - ref.wob[1:],
        "friction_torque": col(rows, "friction_torque") - ref.friction_torque[1:],
        "hole_depth": col(rows, "hole_depth") - hole0 - ref.hole_depth[1:],
        "bit_depth": col(rows, "bit_depth") - hole0 - ref.bit_depth[1:],
        "rop": col(rows, "rop") - ref.rop[1:],
        "bit_axial_speed": col(rows, "bit_axial_speed") - ref.bit_axial_speed[1:],
    }
    limit = {"bit_speed": 2e-4, "hook_load": 0.5, "wob": 10.0, "friction_torque": 1.0,
             "hole_depth": 3e-8, "bit_depth": 2e-7, "rop": 3e-7, "bit_axial_speed": 5e-6}
    worst = {name: float(np.max(np.abs(e))) for name, e in err.items()}
    assert all(worst[name] < limit[name] for name in limit), worst


def test_against_reference_modes_and_event_times(ref_pair):
    """Stuck and on-bottom flags agree on every row (rows within 1 µs of an exact event are
    exempt); each tag, lift-off, stick and break-loose lies in the step ending at the first
    row showing it; stuck rows have exactly 0.0 bit speed."""
    rows, ref = ref_pair
    t = col(rows, "time")
    stuck, on = col(rows, "stuck") > 0.5, col(rows, "on_bottom") > 0.5
    assert np.all(col(rows, "bit_speed")[stuck] == 0.0)
    ev = np.array([e.time for e in ref.events if e.kind != "wearflat"])
    near = _near_event(t, ev)
    assert not ((stuck != ref.stuck[1:]) & ~near).any()
    assert not ((on != ref.on_bottom[1:]) & ~near).any()
    for flag, start, end in ((stuck, "stick", "break_loose"), (on, "tag", "lift")):
        first = t[1:][flag[1:] & ~flag[:-1]]  # first row of each run (none at row 0 here)
        after = t[1:][~flag[1:] & flag[:-1]]  # first row after each run
        for got, kind in ((first, start), (after, end)):
            exact = ref.times(kind)
            exact = exact[exact < t[-1]]
            assert got.size == exact.size, kind
            assert np.all((got - exact >= -1e-9) & (got - exact <= DT + 1e-9)), kind
    assert ref.times("tag")[0] == pytest.approx(t[np.argmax(on)], abs=DT)


def test_free_bit_turns_from_the_first_step():
    """Off bottom the bit has no stuck limit; with no relative damper the string's torque
    on it is exactly 0 at t = 0 and grows as the top drive turns, so it must slip forward
    at once, not stay stuck for the first step."""
    rows = lumped_model(**REF_CASE).run(5)
    assert np.all(col(rows, "stuck") == 0.0)
    assert np.all(col(rows, "bit_speed") > 0.0)
    # J_1 dw_1/dt = k w_sp t at first: w_1 = k w_sp t² / (2 J_1)
    t = col(rows, "time")
    np.testing.assert_allclose(col(rows, "bit_speed"), 432.0 * 1.0 * t**2 / (2 * 388.0),
                               rtol=1e-3)


# --------------------------------------------------------------------------------------
# Axial off: bit-identical to the torsional model
# --------------------------------------------------------------------------------------

# sha256 of rows[:, :10] (C order, float64) of the cases below from the torsional-only
# model (the package without any axial code path): with axial off the rig gives the same
# bits. Bit-for-bit like the golden bag (test/nodes/replay/test_replay_golden.py, which replays the
# paper's case through the rig node); regenerate both after an intended physics change.
BEFORE_AXIAL = {
    "paper": ({}, "111456291cbf4d3931a747edcca189ed905210ea1bafce1112bbd636c8139f25"),
    "geometry10": ({"string.model": "geometry", "string.elements": 10},
                   "5b6df0acfaa1e2860e124c29a3115c6c6353559691da48946336e2f92292f1e3"),
    "pi_speed": ({"drive.mode": "pi_speed"},
                 "1d107b8b457c49c67fd86806bd12849036de162d59f45169b52c089825010028"),
    "wob": ({"friction.bit_radius": 0.1, "friction.wob": 300000.0},
            "53fc3fccc567d5be5a76f35d763d7977b7ea2002d65dd6cab733fa08afff9848"),
}


def _torsional_rows(params: dict, wob_change: bool) -> np.ndarray:
    m = RigModel(RigConfig.from_params(params))
    rows = m.run(20000, 5)
    if wob_change:
        rows = np.vstack([rows, m.run(5000, 5, Commands(wob=500000.0, speed_setpoint=30.0))])
    assert rows.shape[1] == 10
    return np.ascontiguousarray(rows)


@pytest.mark.parametrize("case", list(BEFORE_AXIAL))
def test_axial_off_is_bit_identical_to_before(case):
    params, digest = BEFORE_AXIAL[case]
    rows = _torsional_rows(params, case == "wob")
    assert hashlib.sha256(rows.tobytes()).hexdigest() == digest


AXIAL_ONLY = {
    "string.mass": [1.0, 2.0], "string.axial_stiffness": [3.0e5],
    "string.axial_damping": [7.0], "string.youngs_modulus": 1.0e11,
    "string.axial_damping_per_length": 3.0, "string.bit_mass": 900.0, "mud.density": 2000.0,
    "well.inclination": 60.0, "well.friction_coefficient": 0.4,
    "well.friction_regularization": 0.1, "well.hole_depth": 100.0,
    "well.bit_off_bottom": 50.0, "hoist.line_stiffness": 5.0e5, "hoist.block_speed": 0.5,
    "hoist.max_block_speed": 2.0, "bit.model": "detournay", "bit.radius": 0.3,
    "bit.intrinsic_energy": 1.0e9, "bit.cutting_ratio": 0.9, "bit.contact_strength": 1e8,
    "bit.wearflat_length": 0.01, "bit.friction_coefficient": 0.9,
    "bit.geometry_factor": 1.5, "bit.contact_stiffness": 1.0e9,
}


@pytest.mark.parametrize("case", ["paper", "geometry10", "wob"])
def test_axial_parameters_change_nothing_when_axial_is_off(case):
    params, digest = BEFORE_AXIAL[case]
    rows = _torsional_rows({**params, **AXIAL_ONLY, "axial.enabled": False}, case == "wob")
    assert hashlib.sha256(rows.tobytes()).hexdigest() == digest
    out = RigModel(RigConfig.from_params(AXIAL_ONLY)).outputs()
    assert len(out) == 10 and not hasattr(out, "hook_load")  # the torsional outputs only


# --------------------------------------------------------------------------------------
# Statics: hook load off bottom = buoyed weight
# --------------------------------------------------------------------------------------

GEOMETRY = dict(length=2500.0, pipe_od=0.127, pipe_id=0.108, collar_length=428.9,
                collar_od=0.180, collar_id=0.103, density=7800.0, bit_mass=100.0)


def _geometry_params(elements: int, **extra) -> dict:
    g = GEOMETRY
    return {"string.model": "geometry", "string.elements": elements,
            "string.length": g["length"], "string.pipe_outer_diameter": g["pipe_od"],
            "string.pipe_inner_diameter": g["pipe_id"], "string.collar_length":
            g["collar_length"], "string.collar_outer_diameter": g["collar_od"],
            "string.collar_inner_diameter": g["collar_id"], "string.density": g["density"],
            "string.bit_mass": g["bit_mass"], "bit.model": "detournay", **extra}


def _masses() -> tuple[float, float]:
    """(pipe mass, collar + bit mass), kg, from the geometry: rho A L."""
    g = GEOMETRY
    pipe = g["density"] * math.pi / 4 * (g["pipe_od"] ** 2 - g["pipe_id"] ** 2) * g["length"]
    collar = g["density"] * math.pi / 4 * (g["collar_od"] ** 2 - g["collar_id"] ** 2) \
        * g["collar_length"]
    return pipe, collar + g["bit_mass"]


@pytest.mark.parametrize("elements,mud", [(1, 1200.0), (10, 1200.0), (10, 0.0), (40, 1800.0)])
def test_off_bottom_hook_load_is_buoyed_weight(elements, mud):
    """Vertical well, at rest, off bottom, for 5 s: H = (m_pipe + m_collar + m_bit) g
    (1 - rho_mud/rho_steel) within 0.1 % (the error is about 4e-16); the bit stays where it
    starts."""
    params = _geometry_params(elements, **{"mud.density": mud, "drive.speed_setpoint": 0.0})
    rows = RigModel(RigConfig.from_params({"axial.enabled": True, **params})).run(5000, 10)
    weight = sum(_masses()) * G * (1.0 - mud / GEOMETRY["density"])
    np.testing.assert_allclose(col(rows, "hook_load"), weight, rtol=1e-3)
    np.testing.assert_allclose(col(rows, "hook_load"), weight, rtol=1e-9)
    assert np.all(col(rows, "wob") == 0.0) and np.all(col(rows, "on_bottom") == 0.0)
    np.testing.assert_allclose(col(rows, "bit_depth"), 2929.9 - 1.0, rtol=0, atol=1e-9)


def test_lumped_hook_load_is_buoyed_weight():
    rows = lumped_model(**{"drive.speed_setpoint": 0.0, "well.bit_off_bottom": 1.0}).run(3000)
    weight = (45600.0 + 80150.0) * G * (1.0 - 1200.0 / 7800.0)
    np.testing.assert_allclose(col(rows, "hook_load"), weight, rtol=1e-9)


# --------------------------------------------------------------------------------------
# Inclined well: pick-up and slack-off (soft-string torque and drag)
# --------------------------------------------------------------------------------------

INCLINED = {"well.inclination": 30.0, "well.friction_coefficient": 0.3,
            "string.axial_damping": [3.0e5], "drive.speed_setpoint": 0.0,
            "well.bit_off_bottom": 50.0, "hoist.max_block_speed": 1.0}


@pytest.fixture(scope="module")
def trips():
    """Hook load averaged over the last 5 s of 40 s moving the block up (pick-up) and
    down (slack-off) at 0.1 m/s, no rotation, off bottom."""
    out = {}
    for name, speed in (("pick_up", -0.1), ("slack_off", 0.1)):
        rows = lumped_model(**INCLINED, **{"hoist.block_speed": speed}).run(40000)
        assert np.all(col(rows, "on_bottom") == 0.0)
        late = col(rows, "time") > 35.0
        np.testing.assert_allclose(col(rows, "bit_axial_speed")[late], speed, rtol=1e-3)
        out[name] = float(np.mean(col(rows, "hook_load")[late]))
        assert np.ptp(col(rows, "hook_load")[late]) < 1e-4 * out[name]  # steady
    return out


def test_pick_up_and_slack_off_hook_loads(trips):
    """H = sum m_i g BF (cos theta +- mu_w sin theta), within 0.1 % (claim: ~1 %; measured
    1e-5; the regularisation v/sqrt(v² + v_reg²) alone takes 5e-5 off the drag)."""
    buoyed = (45600.0 + 80150.0) * G * (1.0 - 1200.0 / 7800.0)
    th, mu = math.radians(30.0), 0.3
    assert trips["pick_up"] == pytest.approx(buoyed * (math.cos(th) + mu * math.sin(th)),
                                             rel=1e-3)
    assert trips["slack_off"] == pytest.approx(buoyed * (math.cos(th) - mu * math.sin(th)),
                                               rel=1e-3)
    assert trips["pick_up"] - trips["slack_off"] == pytest.approx(
        2 * mu * math.sin(th) * buoyed, rel=1e-3)


# --------------------------------------------------------------------------------------
# First axial natural frequency: bar with a bottom mass
# --------------------------------------------------------------------------------------

def test_first_axial_frequency_matches_bar_with_bottom_mass():
    """50 elements, no axial damping, top held by a 1e10 N/m line, off bottom; a 1.5 s
    block-speed pulse excites mostly the first mode; its period from the zero crossings of
    the bit's axial speed over ~10 periods must be the continuous bar's,
    k L tan(k L) = m_pipe/m_bottom, f = k c/(2 pi), c = sqrt(E/rho), within 1 %
    (measured: 3e-4; single periods scatter by 6 % from the higher modes, the mean does not)."""
    e_mod = 2.1e11
    params = _geometry_params(50, **{
        "string.youngs_modulus": e_mod, "string.axial_damping_per_length": 0.0,
        "hoist.line_stiffness": 1.0e10, "drive.speed_setpoint": 0.0, "mud.density": 1200.0})
    m = RigModel(RigConfig.from_params({"axial.enabled": True, **params}))
    m.run(1500, commands=Commands(block_speed=0.01))
    rows = m.run(36000, commands=Commands(block_speed=0.0))
    assert np.all(col(rows, "on_bottom") == 0.0)
    t, v = col(rows, "time"), col(rows, "bit_axial_speed")
    up = np.flatnonzero((v[:-1] < 0.0) & (v[1:] >= 0.0))
    crossings = t[up] + (t[up + 1] - t[up]) * (-v[up]) / (v[up + 1] - v[up])
    assert crossings.size >= 8
    period = (crossings[-1] - crossings[0]) / (crossings.size - 1)
    pipe, bottom = _masses()
    kl = brentq(lambda x: x * math.tan(x) - pipe / bottom, 1e-9, math.pi / 2 - 1e-9)
    c = math.sqrt(e_mod / GEOMETRY["density"])
    f_bar = kl / GEOMETRY["length"] * c / (2 * math.pi)
    assert 1.0 / period == pytest.approx(f_bar, rel=1e-2)


# --------------------------------------------------------------------------------------
# Steady drilling with the Detournay law
# --------------------------------------------------------------------------------------

STEADY = {"string.damping": [819.0], "string.axial_damping": [3.0e5],
          "well.bit_off_bottom": 0.02}


@pytest.mark.parametrize("omega,v", [(50.0, 0.01), (20.0, 0.005), (60.0, 0.03)])
def test_steady_drilling_matches_the_bit_law(omega, v):
    """Constant block speed v, ideal top drive at omega, 120 s: ROP -> v, the depth of cut
    d = 2 pi v/omega, WOB = a sigma l + a zeta eps d and torque a² eps d/2 + mu gamma a
    (a sigma l)/2, each within 1 % (measured: 8e-4 at 20 rad/s, where the WOB settles with
    a 14 s time constant 2 pi a zeta eps/(k_axial omega); 5e-8 at 50 rad/s)."""
    rows = lumped_model(**STEADY, **{"drive.speed_setpoint": omega, "hoist.block_speed": v}
                        ).run(120000, 100)
    last = rows[-50:]
    a, eps, zeta, sigma, wear, mu, gamma = 0.108, 2.0e8, 0.6, 6.0e7, 0.0012, 0.6, 1.0
    d = 2 * math.pi * v / omega
    wf = a * sigma * wear
    wob = wf + a * zeta * eps * d
    torque = a * a * eps * d / 2 + mu * gamma * a * wf / 2
    assert np.all(col(last, "on_bottom") == 1.0) and np.all(col(last, "stuck") == 0.0)
    np.testing.assert_allclose(col(last, "bit_speed"), omega, rtol=1e-2)
    np.testing.assert_allclose(col(last, "rop"), v, rtol=1e-2)
    np.testing.assert_allclose(col(last, "depth_of_cut"), d, rtol=1e-2)
    np.testing.assert_allclose(col(last, "wob"), wob, rtol=1e-2)
    np.testing.assert_allclose(col(last, "friction_torque"), torque, rtol=1e-2)
    np.testing.assert_allclose(np.diff(col(last, "hole_depth")) / 0.1, v, rtol=1e-2)
    # the hook carries the rest of the buoyed weight
    buoyed = (45600.0 + 80150.0) * G * (1.0 - 1200.0 / 7800.0)
    np.testing.assert_allclose(col(last, "hook_load"), buoyed - wob, rtol=1e-2)


# --------------------------------------------------------------------------------------
# Stick-slip with the bit-rock law
# --------------------------------------------------------------------------------------

def _drill(omega: float, v: float) -> np.ndarray:
    return lumped_model(**{"string.damping": [300.0], "well.bit_off_bottom": 0.02,
                           "drive.speed_setpoint": omega, "hoist.block_speed": v}).run(30000)


def test_low_speed_high_wob_sticks_and_does_not_cut_while_stuck():
    rows = _drill(3.0, 0.05)
    stuck = col(rows, "stuck") > 0.5
    t = col(rows, "time")
    late = t > 20.0
    runs = [r for r in stick_runs(t, stuck) if r[0] > 20.0]
    assert len(runs) >= 3, "sustained stick-slip"
    assert np.all(col(rows, "bit_speed")[stuck] == 0.0)
    assert np.all(col(rows, "rop")[stuck] == 0.0)
    assert np.all(col(rows, "depth_of_cut")[stuck] == 0.0)
    both = stuck[1:] & stuck[:-1]  # stuck for the whole step
    hole = col(rows, "hole_depth")
    assert both.sum() > 1000
    assert np.all(np.diff(hole)[both] == 0.0)
    assert np.all(np.diff(hole) >= 0.0)
    assert np.all(col(rows, "rop")[~stuck & late] > 0.0)  # it drills while it slips
    assert hole[-1] - hole[np.argmax(late)] > 1e-3
    assert np.all(col(rows, "on_bottom")[late] == 1.0)
    assert col(rows, "wob")[late].min() > 1.5e5  # high WOB (about 6x that of the fast case)


def test_high_speed_rotates_steadily():
    rows = _drill(50.0, 0.05)
    late = col(rows, "time") > 20.0
    assert not np.any(col(rows, "stuck") > 0.5)
    np.testing.assert_allclose(col(rows, "bit_speed")[late], 50.0, rtol=1e-2)
    assert np.all(col(rows, "rop")[late] > 0.0)


# --------------------------------------------------------------------------------------
# Bad inputs
# --------------------------------------------------------------------------------------

def test_cmd_wob_with_axial_names_cmd_block_speed():
    m = lumped_model(**{"well.bit_off_bottom": 1.0})
    before = m.state
    with pytest.raises(ConfigError, match="cmd_block_speed") as info:
        m.command(Commands(wob=1000.0, block_speed=0.01))
    assert info.value.name == "cmd_wob"
    assert m.block_speed_command == 0.0 and np.array_equal(m.state, before)


def test_block_speed_beyond_the_hoist_limit_is_rejected():
    m = lumped_model(**{"hoist.max_block_speed": 0.5})
    m.command(Commands(block_speed=-0.5))
    with pytest.raises(ConfigError, match=r"hoist\.max_block_speed"):
        m.command(Commands(block_speed=0.51))
    with pytest.raises(ConfigError, match="cmd_block_speed"):
        m.command(Commands(block_speed=math.nan))
    assert m.block_speed_command == -0.5
    with pytest.raises(ConfigError, match=r"hoist\.block_speed"):
        lumped_model(**{"hoist.max_block_speed": 0.5, "hoist.block_speed": 0.6})
    with pytest.raises(ConfigError, match="cmd_block_speed"):
        RigModel(RigConfig.from_params({})).command(Commands(block_speed=0.1))


@pytest.mark.parametrize("mud", [7800.0, 9000.0])
def test_mud_denser_than_steel_is_rejected(mud):
    with pytest.raises(ConfigError, match=r"mud\.density"):
        lumped_model(**{"mud.density": mud})


@pytest.mark.parametrize("name", ["bit.radius", "bit.intrinsic_energy", "bit.cutting_ratio",
                                  "bit.contact_stiffness"])
def test_detournay_parameters_zero_are_rejected(name):
    with pytest.raises(ConfigError, match=name.replace(".", r"\.")):
        lumped_model(**{name: 0.0})


def test_stribeck_bit_with_axial_needs_a_bit_radius():
    with pytest.raises(ConfigError, match=r"friction\.bit_radius"):
        lumped_model(**{"bit.model": "stribeck", "friction.bit_radius": 0.0})
    lumped_model(**{"bit.model": "stribeck", "friction.bit_radius": 0.1})  # accepted
