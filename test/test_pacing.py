"""Unit tests of drill_sim_ros.pacing: pure functions of a fake steady clock."""

import math

import pytest

from drill_sim_ros.pacing import (
    LockstepGate,
    RealTimePacer,
    RejectCounter,
    StickSlipWindow,
    TimingStats,
    steps_per_period,
)


def test_steps_per_period_rounds_to_whole_steps():
    assert steps_per_period(1000.0, 100.0) == 10
    assert steps_per_period(1000.0, 1000.0) == 1
    assert steps_per_period(1000.0, 300.0) == 3  # served at 333.3 Hz
    assert steps_per_period(1000.0, 5000.0) == 1
    with pytest.raises(ValueError):
        steps_per_period(1000.0, 0.0)


def test_pacer_integrates_whole_periods_that_are_due():
    p = RealTimePacer(1000.0, 10, 1.0, now=100.0)
    assert p.due(100.0, 0) == 0
    assert p.deadline(0) == pytest.approx(100.010)
    assert p.due(100.0099, 0) == 10  # a hair early still takes its boundary
    assert p.due(100.007, 0) == 0  # but not 30 % of a period early
    assert p.due(100.0105, 0) == 10
    assert p.due(100.0105, 10) == 0
    assert p.deadline(10) == pytest.approx(100.020)


def test_late_tick_catches_up_without_drift():
    p = RealTimePacer(1000.0, 1, 1.0, now=0.0)
    step = 0
    latest = 0.0
    # Ticks woken on time except one stall of 7.3 ms; the step count always tracks
    # floor(wall time * rate) and the stall is integrated at once.
    for i in range(1, 1001):
        now = i * 0.001 + (0.0073 if i == 500 else 0.0)
        latest = max(latest, now)
        n = p.due(now, step)
        if i == 500:
            assert n == 8
        step += n
        assert step == math.floor(latest * 1000 + 0.25)
    assert step == 1000  # no long-term drift


def test_real_time_factor_and_reanchor():
    p = RealTimePacer(1000.0, 10, 2.0, now=0.0)
    assert p.steps_per_second == 2000.0
    assert p.due(0.005, 0) == 10  # twice as fast: a period every 5 ms
    assert p.deadline(10) == pytest.approx(0.010)
    # Pause for 1 s, then re-anchor at resume: no burst of catch-up steps.
    p.anchor(1.010, 20)
    assert p.due(1.010, 20) == 0
    assert p.due(1.015, 20) == 10
    # New publish period (5 steps) and factor: boundaries at multiples of 5 from t = 0.
    p.anchor(2.0, 23, steps_per_period=5, real_time_factor=1.0)
    assert p.next_boundary(23) == 25
    assert p.due(2.002, 23) == 2
    with pytest.raises(ValueError):
        p.anchor(3.0, 0, real_time_factor=0.0)


def test_timing_stats_windows_and_totals():
    s = TimingStats(now=0.0, sim_time=0.0)
    for i in range(1, 11):
        s.tick(lateness=0.0001 * i, periods=1, work=0.0002, now=i * 0.1, period=0.1)
    s.tick(lateness=0.25, periods=3, work=0.001, now=1.35, period=0.1)
    snap = s.snapshot(now=2.0, sim_time=2.0)
    assert snap["achieved_real_time_factor"] == pytest.approx(1.0)
    assert snap["ticks"] == 11
    assert snap["overruns"] == 1 and snap["skipped_publications"] == 2
    assert snap["worst_lateness_s"] == pytest.approx(0.25)
    assert snap["worst_tick_work_s"] == pytest.approx(0.001)
    assert snap["tick_jitter_p99_s"] == pytest.approx(0.25)  # the 350-ms interval
    s.tick(lateness=-0.001, periods=1)  # early wake counts as 0 lateness
    snap = s.snapshot(now=3.0, sim_time=2.5)
    assert snap["achieved_real_time_factor"] == pytest.approx(0.5)
    assert snap["overruns"] == 0 and snap["overruns_total"] == 1
    assert snap["worst_lateness_s"] == 0.0 and snap["worst_lateness_total_s"] == 0.25
    assert math.isnan(snap["tick_jitter_p99_s"])
    s.restart(now=10.0, sim_time=0.0)  # after a reset: sim time went back
    assert s.snapshot(now=11.0, sim_time=1.0)["achieved_real_time_factor"] == 1.0


def test_stick_slip_window_matches_the_batch_definition():
    w = StickSlipWindow(window_s=2.0)
    assert math.isnan(w.ssi()) and math.isnan(w.stick_fraction())
    # 0..0.99 s: stuck; 1..1.99 s at 100 rad/s; mean 50 -> SSI = 100 / (2 * 50) = 1.
    for i in range(200):
        t = i * 0.01
        w.add(t, 0.0 if t < 1.0 else 100.0, t < 1.0)
    assert w.ssi() == pytest.approx(1.0)
    assert w.stick_fraction() == pytest.approx(0.5)
    # Two more seconds at a steady 60 rad/s push the stick-slip out of the window.
    for i in range(200, 400):
        w.add(i * 0.01, 60.0, False)
    assert w.ssi() == 0.0 and w.stick_fraction() == 0.0
    assert w.count == 200
    w.clear()
    assert w.count == 0
    w.add(0.0, -1.0, False)
    assert math.isnan(w.ssi())  # mean <= 0


def test_lockstep_gate():
    g = LockstepGate(reoffer_interval=0.5)
    assert g.should_reoffer(0.0)
    g.offered(0.0)
    assert not g.should_reoffer(0.4) and g.should_reoffer(0.5)
    assert g.on_command(paused=False) and g.periods == 1
    assert not g.should_reoffer(10.0)  # a controller is there
    assert not g.on_command(paused=True) and not g.on_command(paused=True)
    assert g.on_resume() and g.periods == 2  # one period for the held commands
    assert not g.on_resume()
    g.on_reset()
    assert g.should_reoffer(11.0)


def test_reject_counter():
    r = RejectCounter()
    assert r.reject("cmd_speed", "a") == 1
    assert r.reject("cmd_speed", "b") == 2
    r.reject("cmd_wob", "c")
    assert r.total == 3 and r.counts == {"cmd_speed": 2, "cmd_wob": 1} and r.last_reason == "c"
