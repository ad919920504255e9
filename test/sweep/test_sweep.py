"""`drill-sim sweep` on one machine: the file's checks, the results directory, resume,
failing cases, and pools of any size giving the same bits as a case run alone."""

import csv
import json
import math
import shutil
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from drill_sim_ros.cli import main
from drill_sim_ros.physics import RigConfig
from drill_sim_ros.physics.batch import case_metrics
from drill_sim_ros.simulate import simulate
from drill_sim_ros.sweep import run
from drill_sim_ros.sweep.cases import run_case, run_chunk
from drill_sim_ros.sweep.spec import load_sweep

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "config" / "paper_table1.yaml"
WOB = ROOT / "config" / "paper_wob.yaml"

SMALL = f"""
base: {PAPER}
duration: 8.0
window: 3.0
initial: both
axes:
  drive.speed_setpoint: {{start: 10.0, stop: 60.0, num: 3}}
  friction.static_torque: [50000.0, 57950.0]
"""


def _write(tmp_path: Path, text: str, name: str = "sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _rows(out: Path) -> list[list[str]]:
    with open(out / "results.csv", newline="") as f:
        return list(csv.reader(f))


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The small sweep run once with one worker process."""
    tmp = tmp_path_factory.mktemp("small")
    path = _write(tmp, SMALL)
    assert main(["sweep", str(path), "--out", str(tmp / "out"), "--workers", "1"]) == 0
    return path, tmp / "out"


def test_outputs(small):
    _, out = small
    assert {p.name for p in out.iterdir()} == {"results.csv", "results.parquet",
                                               "sweep.json", "map.png"}
    rows = _rows(out)
    assert rows[0] == ["case", "drive.speed_setpoint", "friction.static_torque", "initial",
                       "stick_slip_index", "stick_fraction", "peak_over_top_drive_speed",
                       "period_s", "mean_bit_speed_rad_s", "mean_surface_torque_nm",
                       "max_surface_torque_nm", "error"]
    assert [r[0] for r in rows[1:]] == [str(i) for i in range(12)]
    assert [r[3] for r in rows[1:7]] == ["rest", "steady"] * 3
    table = pq.read_table(out / "results.parquet").to_pydict()
    assert table["case"] == list(range(12))
    assert [("" if math.isnan(v) else repr(v)) for v in table["stick_slip_index"]] == \
        [r[4] for r in rows[1:]]
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["status"] == "complete" and meta["cases"] == 12 and meta["failed"] == 0
    assert meta["package_version"] and meta["wall_time_s"] > 0 and meta["cases_per_s"] > 0
    assert meta["sweep"]["axes"]["friction.static_torque"] == [50000.0, 57950.0]


def test_a_case_is_bit_identical_to_drill_sim_simulate(small):
    _, out = small
    row = _rows(out)[1 + 8]  # speed 60, Ma 50000, from rest
    assert row[1:4] == ["60.0", "50000.0", "rest"]
    cfg = RigConfig.from_params({"drive.speed_setpoint": 60.0,
                                 "friction.static_torque": 50000.0})
    plain = simulate(cfg, 8.0, 100.0, window=3.0).summary["metrics"]
    assert float(row[4]) == plain["stick_slip_index"]
    assert float(row[5]) == plain["stick_fraction"]
    assert float(row[6]) == plain["peak_over_top_drive_speed"]
    assert float(row[8]) == plain["mean_bit_speed_rad_s"]
    steady = case_metrics(cfg, 8.0, 3.0, initial="steady")
    assert float(_rows(out)[1 + 9][4]) == steady["stick_slip_index"]


def test_two_workers_give_the_same_results(small, tmp_path):
    """Chunks of one case run alone; the fixture's single worker runs its cases in pairs."""
    path, out = small
    assert main(["sweep", str(path), "--out", str(tmp_path / "two"), "--workers", "2",
                 "--chunk-size", "1"]) == 0
    assert _rows(tmp_path / "two") == _rows(out)


def test_resume_after_interruption(small, tmp_path):
    path, out = small
    again = tmp_path / "again"
    again.mkdir()
    for name in ("sweep.json", "results.csv"):
        (again / name).write_bytes((out / name).read_bytes())
    lines = (again / "results.csv").read_text().splitlines(keepends=True)
    # five finished rows (out of order, as chunks finish) and half a row cut by a kill
    (again / "results.csv").write_text("".join([lines[0], *lines[6:1:-1], lines[9][:17]]))
    assert main(["sweep", str(path), "--out", str(again), "--workers", "2"]) == 0
    assert _rows(again) == _rows(out)
    meta = json.loads((again / "sweep.json").read_text())
    assert meta["cases_run"] == 7 and meta["cases_done"] == 12


def test_finished_sweep_runs_nothing(small, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(run, "NOTICE_AFTER", 0.0)
    path, done = small
    out = tmp_path / "out"
    shutil.copytree(done, out)  # a run of its own: the shared results stay the first run's
    before = _rows(out)
    assert main(["sweep", str(path), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "this run 0 cases" in captured.out
    assert "no results yet" not in captured.err  # nothing to wait for
    assert _rows(out) == before


def test_a_slow_first_chunk_is_announced_once(small, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(run, "NOTICE_AFTER", 0.0)  # the pool's start alone takes longer
    path, out = small
    assert main(["sweep", str(path), "--out", str(tmp_path / "again"), "--workers", "1",
                 "--chunk-size", "4"]) == 0
    err = capsys.readouterr().err
    assert err.count("drill-sim: no results yet") == 1, err
    assert "compiles the physics kernels" in err and "its 4 cases" in err
    assert _rows(tmp_path / "again") == _rows(out)


def test_a_directory_with_another_sweep_is_refused(small, tmp_path, capsys):
    _, out = small
    other = _write(tmp_path, SMALL.replace("duration: 8.0", "duration: 9.0"))
    before = (out / "results.csv").read_bytes()
    assert main(["sweep", str(other), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "holds a different sweep" in err
    assert (out / "results.csv").read_bytes() == before
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "notes.txt").write_text("mine")
    assert main(["sweep", str(other), "--out", str(stray)]) == 2
    assert "holds no sweep" in capsys.readouterr().err


def test_a_chunk_in_pairs_gives_each_case_alone(tmp_path):
    """Odd chunks, a failing case, and cases that cannot pair (another drive): run_chunk's
    rows are run_case's, field by field."""
    path = _write(tmp_path, f"""
base: {PAPER}
duration: 3.0
window: 1.0
initial: both
axes:
  friction.static_torque: [30000.0, 57950.0]
  friction.coulomb_torque: [20000.0, 40000.0]
  drive.mode: [ideal_speed, pi_speed]
""")
    sweep = load_sweep(path)
    cases = sweep.cases()
    for chunk in (cases, cases[:7], cases[3:8], cases[6:8]):
        got, alone = run_chunk(sweep, chunk), [run_case(sweep, case) for case in chunk]
        assert [r["error"] != "" for r in alone] == [
            (c["friction.static_torque"], c["friction.coulomb_torque"]) == (30000.0, 40000.0)
            for c in chunk]
        assert [json.dumps(r) for r in got] == [json.dumps(r) for r in alone]


def test_a_chunk_pairs_cases_of_the_same_drive_when_drives_alternate(tmp_path, monkeypatch):
    """With drive.mode as the last (fastest) axis, neighbours have different drives; the
    chunk still runs every case in a pair with one of its own drive."""
    from drill_sim_ros.sweep import cases as cases_module

    path = _write(tmp_path, f"""
base: {PAPER}
duration: 2.0
window: 1.0
initial: rest
axes:
  drive.speed_setpoint: [20.0, 30.0, 40.0, 50.0]
  drive.mode: [ideal_speed, pi_speed]
""")
    sweep = load_sweep(path)
    pairs = []
    real = cases_module.pair_metrics

    def recording(configs, *args, **kwargs):
        pairs.append(tuple(c.values["drive.mode"] for c in configs))
        return real(configs, *args, **kwargs)

    monkeypatch.setattr(cases_module, "pair_metrics", recording)
    chunk = sweep.cases()
    assert [c["drive.mode"] for c in chunk[:2]] == ["ideal_speed", "pi_speed"]
    got = run_chunk(sweep, chunk)
    assert sorted(pairs) == [("ideal_speed",) * 2] * 2 + [("pi_speed",) * 2] * 2
    assert [json.dumps(r) for r in got] == [json.dumps(run_case(sweep, c)) for c in chunk]


def test_failing_cases_get_an_error_row(tmp_path):
    path = _write(tmp_path, f"""
base: {PAPER}
duration: 2.0
window: 1.0
axes:
  friction.static_torque: [30000.0, 57950.0]
  friction.coulomb_torque: [20000.0, 40000.0]
""")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    rows = {tuple(r[1:3]): r for r in _rows(tmp_path / "out")[1:]}
    bad = rows[("30000.0", "40000.0")]
    assert "friction.coulomb_torque: must not exceed" in bad[-1] and bad[4] == ""
    assert all(r[-1] == "" and r[5] for k, r in rows.items() if k != ("30000.0", "40000.0"))
    meta = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert meta["failed"] == 1


def test_controller_in_the_loop(tmp_path):
    path = _write(tmp_path, f"""
base: {PAPER}
controller: {{mode: constant}}
duration: 60.0
window: 10.0
axes:
  controller.mode: [constant, ztorque]
""")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    rows = _rows(tmp_path / "out")[1:]
    assert [r[1] for r in rows] == ["constant", "ztorque"]
    assert float(rows[0][3]) > 0.5 and float(rows[1][3]) < 0.01


BAD = [
    ("axes:\n  drive.speed_sepoint: [1.0, 2.0]", "axes.drive.speed_sepoint: unknown parameter"),
    ("axes:\n  drive.speed_setpoint: [10.0, 150.0]",
     "axes.drive.speed_setpoint: value 150.0: drive.speed_setpoint: |150| rad/s exceeds"),
    ("axes:\n  friction.stribeck_exponent: [1.0, 9.0]",
     "axes.friction.stribeck_exponent: value 9.0: friction.stribeck_exponent: must be <= 4"),
    ("axes:\n  drive.speed_setpoint: []", "axes.drive.speed_setpoint: no values"),
    ("axes: {}", "axes: expected a mapping"),
    ("axes:\n  drive.speed_setpoint: {start: 1.0, stop: 5.0, num: 0}",
     "axes.drive.speed_setpoint.num: expected a positive integer"),
    ("axes:\n  friction.wob: [100000.0, 200000.0]", "axes.friction.wob: has no effect"),
    ("axes:\n  controller.impedance: [200.0, 400.0]",
     "axes.controller.impedance: a controller parameter, but the sweep has no 'controller:'"),
    ("axes:\n  drive.speed_setpoint: [1.0]\ncolour: red", "colour: unknown entry"),
    ("axes:\n  drive.speed_setpoint: [1.0]\ninitial: moving", "initial: must be rest"),
    ("axes:\n  drive.speed_setpoint: [1.0]\ncontroller: {mode: fast}",
     "controller: mode: must be one of"),
]


@pytest.mark.parametrize("tail,message", BAD)
def test_bad_sweep_files(tmp_path, capsys, tail, message):
    path = _write(tmp_path, f"base: {PAPER}\nduration: 5.0\n{tail}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"drill-sim: error: {path}: {message}"), err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_missing_base_and_bad_duration(tmp_path, capsys):
    path = _write(tmp_path, "base: nowhere.yaml\nduration: 5.0\naxes:\n  rate_hz: [1.0]\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "base: " in capsys.readouterr().err and not (tmp_path / "o").exists()
    path = _write(tmp_path, f"base: {PAPER}\nduration: -1\naxes:\n  rate_hz: [1.0]\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "duration: expected a positive number" in capsys.readouterr().err


def test_wob_axis_with_friction_from_wob(tmp_path):
    path = _write(tmp_path, f"""
base: {WOB}
duration: 4.0
window: 1.0
axes:
  friction.wob: [300000.0, 670718.0]
""")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    rows = _rows(tmp_path / "out")[1:]
    assert not math.isclose(float(rows[0][5]), float(rows[1][5]))


def test_without_dask_the_scheduler_option_is_one_line(small, tmp_path, capsys, monkeypatch):
    path, _ = small
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)  # not installed
    assert main(["sweep", str(path), "--out", str(tmp_path / "o"), "--scheduler", "local"]) == 2
    err = capsys.readouterr().err
    assert err == "drill-sim: error: --scheduler needs Dask: pip install " \
                  "'drill_sim_ros[cluster]'\n"
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("name,cases", [("paper_map", 5000), ("ztorque_envelope", 5000),
                                        ("regenerative_map", 1590)])
def test_presets_load_and_are_installed(name, cases):
    from drill_sim_ros.sweep.spec import load_sweep

    assert load_sweep(ROOT / "config" / "sweeps" / f"{name}.yaml").size == cases
    assert 'glob("config/sweeps/*.yaml")' in (ROOT / "setup.py").read_text()
    assert (ROOT / "docs" / f"{name}.png").is_file()


def test_a_sweep_over_a_surveyed_well(tmp_path):
    """A base file with a survey (the build-and-hold preset) sweeps: a friction axis
    changes the surface torque of the rotating string."""
    path = _write(tmp_path, f"""
base: {ROOT / "config" / "drilling_build_hold.yaml"}
duration: 3.0
window: 1.0
axes:
  well.friction_coefficient: [0.1, 0.3]
""")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    head, *rows = _rows(tmp_path / "out")
    assert len(rows) == 2 and [row[head.index("error")] for row in rows] == ["", ""]
    torque = [float(row[head.index("mean_surface_torque_nm")]) for row in rows]
    assert 0.0 < torque[0] < torque[1]
