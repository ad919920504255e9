"""RigModel behaviour: exact stick, determinism, block independence, commands, reset."""

import math

import numpy as np
import pytest

from drill_sim_ros.physics import COLUMN as COL
from drill_sim_ros.physics import Commands, ConfigError, RigConfig, RigModel


def paper(**extra):
    return RigModel(RigConfig.from_params(extra))


def test_bit_starts_stuck_and_breaks_loose_at_the_analytic_time():
    model = paper()
    rows = model.run(4000)
    stuck = rows[:, COL["stuck"]]
    # Ideal top drive at 50 rad/s, bit stuck: twist = 50 t, so C·50·t = Ma at t = Ma/(50 C).
    t_break = 57950.0 / (432.0 * 50.0)
    first_slip = rows[np.argmax(stuck == 0.0), COL["time"]]
    assert t_break < first_slip <= t_break + model.dt + 1e-12
    assert np.all(rows[stuck == 1.0, COL["bit_speed"]] == 0.0)
    # While stuck the friction balances the string exactly and the bit torque is zero.
    held = rows[stuck == 1.0]
    assert np.all(np.abs(held[:, COL["friction_torque"]]) <= 57950.0)
    assert np.allclose(held[:, COL["bit_torque"]], 0.0, atol=1e-9)


def test_blocks_and_single_steps_are_bit_identical():
    a, b, c = paper(), paper(), paper()
    whole = a.run(6000)
    blocks = np.concatenate([b.run(n) for n in (1, 999, 2500, 2500)])
    singles = np.array([c.step() for _ in range(6000)])
    assert np.array_equal(whole, blocks)
    assert np.array_equal(whole, singles)


def test_decimated_rows_lie_on_the_step_grid():
    a, b = paper(), paper()
    every = a.run(3000)[9::10]
    assert np.array_equal(np.concatenate([b.run(7, every=10), b.run(2993, every=10)]), every)


def test_reset_restores_the_initial_state():
    model = paper()
    first = model.run(3000)
    model.command(Commands(speed_setpoint=30.0))
    model.run(500)
    initial = model.reset()
    assert initial.time == 0.0 and initial.bit_speed == 0.0
    assert np.array_equal(model.run(3000), first)


@pytest.mark.parametrize(
    "commands",
    [Commands(speed_setpoint=math.nan), Commands(speed_setpoint=math.inf),
     Commands(speed_setpoint=1e3), Commands(torque=-1e6), Commands(wob=-1.0),
     Commands(wob=math.nan)],
)
def test_bad_commands_are_rejected_and_change_nothing(commands):
    model, ref = paper(), paper()
    model.run(100)
    ref.run(100)
    with pytest.raises(ConfigError):
        model.command(commands)
    assert np.array_equal(model.run(2000), ref.run(2000))


def test_torque_drive_and_pi_drive_reach_a_steady_rotation():
    pi = paper(**{"drive.mode": "pi_speed", "friction.static_torque": 20000.0,
                  "friction.coulomb_torque": 15000.0})
    rows = pi.run(60000, every=100)
    late = rows[-100:]
    assert np.all(np.isfinite(rows))
    assert np.mean(late[:, COL["top_drive_speed"]]) == pytest.approx(50.0, rel=0.02)
    assert np.max(np.abs(rows[:, COL["motor_torque"]])) <= 100000.0
    tq = paper(**{"drive.mode": "torque", "drive.torque": 20000.0})
    rows = tq.run(200000, every=10)
    # A torque step M winds the string up to at most 2M (undamped overshoot), below Ma = 57950,
    # so the bit never breaks loose; ground damping then slowly shrinks the swing about M.
    assert np.all(rows[:, COL["stuck"]] == 1.0)
    assert np.all(rows[:, COL["motor_torque"]] == 20000.0)
    assert rows[:, COL["string_torque"]].max() == pytest.approx(40000.0, rel=0.02)
    swing = np.abs(rows[:, COL["string_torque"]] - 20000.0)
    assert swing[-3000:].max() < 0.7 * swing[:3000].max()


def test_wob_change_takes_effect_between_steps():
    model = paper(**{"friction.bit_radius": 0.1, "friction.static_coefficient": 1.0,
                     "friction.coulomb_coefficient": 0.6, "friction.wob": 1e6})
    assert model.friction_torques == pytest.approx((1e5, 6e4))
    model.run(1000)
    assert model.outputs().stuck == 1.0
    model.command(Commands(wob=1e5))  # Ma drops to 1e4 N·m < the string torque
    assert model.step().stuck == 0.0


def test_structural_change_needs_reset():
    model = paper()
    cfg = model.config.with_updates({"string.stiffness": [500.0]})
    with pytest.raises(ConfigError, match=r"string\.stiffness"):
        model.apply(cfg)
    model.apply(model.config.with_updates({"friction.static_torque": 60000.0}))
    assert model.friction_torques[0] == 60000.0
    model.reset(cfg)
    assert model.config.chain.stiffness[0] == 500.0


def test_stiff_chain_gets_substeps_and_stays_finite():
    n = 200
    model = RigModel(RigConfig.from_params({
        "string.model": "geometry", "string.elements": n, "rate_hz": 200.0,
        "publish_rate_hz": 100.0}))
    assert model.nsub > 1
    rows = model.run(4000, every=20)
    assert np.all(np.isfinite(rows))
    assert rows[:, COL["bit_speed"]].max() < 200.0
