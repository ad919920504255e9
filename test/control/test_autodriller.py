"""Unit tests of the auto-driller against a simple drilling plant written here (no rig).

The plant: the block lowers at the commanded speed (a stiff draw-works); the bit hangs from
it through a spring of stiffness K_EFF, so that on bottom WOB = K_EFF·(x - hole), x the
depth the bit would have with no load on it; the bit drills at ROP = (WOB - W0)/R_B above
the threshold W0 (0 off bottom); the surface torque is T0 + MU_T·WOB and the hook load
H0 - WOB. Nominal drilling at the 100 kN default setpoint: ROP = 4.5 mm/s (16 m/h), torque
14 kN·m.
"""

import itertools
import math

import pytest

from drill_sim_ros.control import Controller, Measurements, Settings
from drill_sim_ros.surface_wob import ZERO_TIME

K_EFF = 3.0e5  # N/m
R_B = 2.0e7  # N·s/m, drilling resistance dWOB/dROP
W0 = 1.0e4  # N, WOB below which the bit does not cut
MU_T = 0.1  # m, dT/dWOB
T0 = 4.0e3  # N·m, off-bottom torque
H0 = 1.2e6  # N, off-bottom hook load
DT = 0.01  # s, control period
GAP = 1.0  # m, bit off bottom at the start


class Plant:
    """Block, spring, bit and hole."""

    def __init__(self, gap=GAP):
        self.x = 0.0  # m, unloaded bit depth (moves with the block)
        self.hole = gap  # m, hole depth
        self.speed = 0.0  # m/s, block speed (= the command in force)
        self.steps = 0

    @property
    def t(self):
        return self.steps * DT

    @property
    def wob(self):
        return K_EFF * max(0.0, self.x - self.hole)

    @property
    def rop(self):
        return max(0.0, self.wob - W0) / R_B

    def measure(self):
        w = self.wob
        return Measurements(string_torque=T0 + MU_T * w, top_drive_speed=12.0,
                            hook_load=H0 - w, wob=w, rop=self.rop, block_speed=self.speed)

    def step(self, speed):
        """Hold ``speed`` for one control period (explicit Euler: the plant's fastest time
        constant, R_B/K_EFF = 67 s, is 6700 periods)."""
        self.speed = speed
        rop = self.rop
        self.x += speed * DT
        self.hole += rop * DT
        self.steps += 1


def run(duration, values=None, schedule=(), plant=None):
    """Closed loop for ``duration`` s; rows (t, command, wob, rop, torque, limiting loop)."""
    plant = plant or Plant()
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller", **(values or {})}))
    pending = list(schedule)
    rows = []
    while plant.t < duration - 1e-9:
        while pending and pending[0][0] <= plant.t + 1e-9:
            ctl.configure(Settings.from_values(pending.pop(0)[1], base=ctl.settings))
        m = plant.measure()
        v = ctl.update_hoist(plant.t, m)
        rows.append((plant.t, v, m.wob, m.rop, m.string_torque, ctl.hoist.limiting))
        plant.step(v)
    return rows


def between(rows, t0, t1=math.inf):
    return [r for r in rows if t0 <= r[0] < t1]


def tag_time(rows):
    return next(r[0] for r in rows if r[2] > 0.0)


def test_lowers_at_the_speed_limit_until_bottom_then_holds_the_wob_setpoint():
    rows = run(400.0)
    tag = tag_time(rows)
    off = [r[1] for r in rows if r[0] < tag]
    assert off[0] == 0.0  # engaged from rest
    assert [v for v in off if v > 0.0199] and max(off) == pytest.approx(0.02)  # the cap
    cruise = [v for t, v, *_ in rows if 2.5 <= t < tag]  # after the 2 s ramp
    assert all(v == pytest.approx(0.02) for v in cruise)
    assert 50.0 < tag < 52.0  # 1 m at 0.02 m/s after the ramp
    assert max(r[2] for r in rows) < 1.02e5  # no WOB overshoot at tagging
    steady = between(rows, 200.0)
    assert all(abs(r[2] - 1.0e5) < 2.0e3 for r in steady)  # within 2 %
    assert all(r[5] == "wob" for r in steady)
    assert steady[-1][1] == pytest.approx(steady[-1][3], rel=1e-3)  # block follows the bit
    assert steady[-1][3] == pytest.approx((1.0e5 - W0) / R_B, rel=1e-3)


def test_acceleration_limit_holds_and_binds():
    rows = run(120.0, {"block_acceleration_limit": 0.004})
    steps = [abs(b[1] - a[1]) for a, b in itertools.pairwise(rows)]
    assert max(steps) <= 0.004 * DT * (1 + 1e-9)
    assert max(steps) == pytest.approx(0.004 * DT)
    assert rows[int(2.0 / DT)][1] == pytest.approx(0.008)  # ramping at 0.004 m/s^2


@pytest.mark.parametrize("name,limit,index", [("rop", 3.0e-3, 3),
                                              ("torque", 1.1e4, 4)])
def test_a_limit_takes_over_when_it_binds_and_hands_back_without_windup(name, limit, index):
    key = "rop_limit" if name == "rop" else "torque_limit_autodriller"
    default = Settings.from_values()[key]
    rows = run(650.0, {key: limit}, schedule=[(400.0, {key: default})])
    limited = between(rows, 300.0, 400.0)
    assert all(r[5] == name for r in limited)
    assert all(abs(r[index] - limit) < 0.02 * limit for r in limited)
    assert all(r[2] < 0.9e5 for r in limited)  # WOB held below its setpoint
    after = between(rows, 400.0)
    assert after[-1][5] == "wob"
    # The WOB loop resumes from the speed in force: a wound-up integral (250 s at
    # 20-30 kN of error) would overshoot by tens of kN.
    assert max(r[2] for r in after) < 1.03e5
    assert all(abs(r[2] - 1.0e5) < 2.0e3 for r in between(rows, 550.0))


def test_hook_load_source_holds_the_block_for_the_zero_then_gives_the_wob_source_result():
    by_wob = run(300.0)
    by_hook = run(300.0 + ZERO_TIME, {"wob_source": "hook_load"})
    zeroed = next(i for i, r in enumerate(by_hook) if r[0] >= ZERO_TIME - 1e-9)
    assert all(r[1] == 0.0 for r in by_hook[:zeroed])  # the block held while zeroing
    shifted = by_hook[zeroed - 1:zeroed - 1 + len(by_wob)]  # then the same run, later
    assert len(shifted) == len(by_wob)
    assert max(abs(a[1] - b[1]) for a, b in zip(by_wob, shifted, strict=True)) < 1e-9
    assert max(abs(a[2] - b[2]) for a, b in zip(by_wob, shifted, strict=True)) < 1e-3


def engage(ctl, t0, hook_load):
    """Updates over ZERO_TIME s off bottom, rotating, block still: the zero is taken."""
    for k in range(round(ZERO_TIME / DT) + 1):
        ctl.update_hoist(t0 + k * DT, Measurements(hook_load=hook_load + (-1) ** k * 1e3,
                                                   top_drive_speed=12.0, block_speed=0.0))


def test_hook_load_wob_is_counted_from_the_mean_load_after_engagement():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller",
                                           "wob_source": "hook_load"}))
    ctl.update_hoist(0.0, Measurements(hook_load=H0))
    assert math.isnan(ctl.hoist.measured_wob(Measurements(hook_load=H0)))  # being zeroed
    engage(ctl, 0.0, H0)
    assert ctl.hoist.off_bottom_hook_load == pytest.approx(H0, abs=1e3 / 1000)
    assert ctl.hoist.measured_wob(Measurements(hook_load=H0 - 5.0e4)) == pytest.approx(5.0e4,
                                                                                       abs=1.0)
    ctl.configure(Settings.from_values({"hoist_mode": "none"}, base=ctl.settings))
    ctl.configure(Settings.from_values({"hoist_mode": "autodriller"}, base=ctl.settings))
    engage(ctl, 20.0, H0 - 1.0e4)  # re-engaged: a new zero
    assert ctl.hoist.off_bottom_hook_load == pytest.approx(H0 - 1.0e4, abs=1.0)


def test_wob_above_setpoint_hoists_no_faster_than_the_limit():
    plant = Plant(gap=-1.0)  # 1 m into the rock: 300 kN on the bit
    rows = run(60.0, {"block_speed_limit": 0.005, "block_acceleration_limit": 1.0}, plant=plant)
    assert min(r[1] for r in rows) == pytest.approx(-0.005)
    assert all(r[1] >= -0.005 - 1e-12 for r in rows)


def test_none_sends_nothing_and_engaging_starts_from_the_block_speed():
    ctl = Controller()
    m = Measurements(wob=5.0e4, rop=2.0e-3, string_torque=9.0e3, block_speed=3.0e-3)
    assert ctl.update_hoist(0.0, m) is None
    ctl.configure(Settings.from_values({"hoist_mode": "autodriller"}, base=ctl.settings))
    assert ctl.update_hoist(0.01, m) == 3.0e-3  # bumpless: the block's own speed
    assert ctl.update_hoist(0.02, m) == pytest.approx(3.0e-3 + 0.01 * DT)  # then ramps


def test_hoist_parameters_leave_the_rotation_law_alone():
    def speeds(change):
        ctl = Controller(Settings.from_values({"mode": "ztorque", "hoist_mode": "autodriller"}))
        out = []
        for k in range(50):
            if k == 20:
                ctl.configure(Settings.from_values(change, base=ctl.settings))
            m = Measurements(string_torque=3.0e4 + 100.0 * k, top_drive_speed=50.0, wob=0.0,
                             rop=0.0)
            out.append(ctl.update(k * DT, m))
        return out

    assert speeds({"wob_setpoint": 5.0e4, "hoist_mode": "none"}) == speeds({})
    assert speeds({"impedance": 200.0}) != speeds({})  # a rotation change does restart it


def test_missing_measurement_brings_the_block_to_rest():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller"}))
    m = Measurements(wob=0.0, rop=0.0, string_torque=T0, block_speed=0.01)
    assert ctl.update_hoist(0.0, m) == 0.01
    v = ctl.update_hoist(0.5, Measurements(wob=0.0, string_torque=T0))  # no rop
    assert v == pytest.approx(0.01 - 0.5 * 0.01) and ctl.hoist.limiting is None
    assert ctl.update_hoist(2.0, Measurements(wob=0.0, string_torque=T0)) == 0.0


def test_restarts_when_time_goes_back():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller"}))
    m = Measurements(wob=0.0, rop=0.0, string_torque=T0, block_speed=0.0)
    ctl.update_hoist(100.0, m)
    assert ctl.update_hoist(101.0, m) == pytest.approx(0.01)
    assert ctl.update_hoist(5.0, m) == 0.0  # re-engaged from the measured speed


@pytest.mark.parametrize("values,word", [
    ({"hoist_mode": "winch"}, "hoist_mode"),
    ({"wob_source": "strain"}, "wob_source"),
    ({"wob_setpoint": -1.0}, "wob_setpoint"),
    ({"rop_limit": 30.0}, "rop_limit"),
    ({"block_speed_limit": 0.0}, "block_speed_limit"),
    ({"block_acceleration_limit": math.nan}, "finite"),
    ({"autodriller.wob_kp": 0.0}, "autodriller.wob_kp"),
    ({"autodriller.integral_time": 0.0}, "autodriller.integral_time"),
    ({"torque_limit_autodriller": "high"}, "number"),
])
def test_settings_reject_bad_autodriller_values_in_one_line(values, word):
    with pytest.raises(ValueError, match=word) as info:
        Settings.from_values(values)
    assert "\n" not in str(info.value)
