"""docs/performance.md's headline figures and results table match the committed
bench results file (``tools/performance_tables.py``), and the rendering says what the
figures are: met or not, a missing figure or marker a one-line error."""

import copy
import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "performance_tables.py"
_spec = importlib.util.spec_from_file_location("performance_tables", TOOL)
pt = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pt)

#: Every figure the two tables read, as dotted keys: a small run that meets every target.
FIGURES = {
    "physics.paper_case_1khz_no_recording": {"median_x_real_time": 5000.0, "min": 4000.0,
                                             "repeats": 3},
    "physics.paper_case_1khz_100hz_bag": {"median_x_real_time": 900.0, "min": 800.0,
                                          "repeats": 3},
    "physics.geometry_50_elements_1khz": {"median_x_real_time": 1500.0, "min": 1400.0,
                                          "repeats": 3},
    "physics.axial_torsional_2_nodes_1khz_drilling": {"median_x_real_time": 1000.0,
                                                      "min": 900.0, "repeats": 3},
    "physics.axial_torsional_50_elements_1khz_drilling": {"median_x_real_time": 70.0,
                                                          "min": 60.0, "repeats": 3},
    "physics.one_hour_100hz_bag_memory": {"peak_rss_mib": 180.0, "sim_seconds": 3600.0,
                                          "rss_mib_at_600s": 170.0, "rss_mib_at_end": 180.0},
    "sweep.batch_kernel_paper_case_1khz": {
        "pair_of_paper_cases": {"median_x_real_time": 20000.0, "ns_per_case_step": 50.0},
        "one_case": {"median_x_real_time": 12000.0},
        "paper_with_45_rad_s": {"median_x_real_time": 16000.0}},
    "sweep.step_floor_paper_case_1khz": {"minimal_rk4": {"median_ns_per_step": 40.0},
                                         "register_step": {"median_ns_per_step": 55.0}},
    "sweep.map": {"grid": "50 x 50", "pool_2": {"median_wall_s": 20.0, "cases_per_s": 125.0,
                                                "median_run_phase_s": 17.0},
                  "pool_1": {"median_wall_s": 30.0}, "dask_2": {"median_wall_s": 21.0},
                  "pool_scaling_1_to_2": 1.5, "dask_scaling_1_to_2": 1.6,
                  "dask_2_over_pool_2": 1.05, "dask_2_over_pool_2_paired": {"median": 1.04}},
    "rig.real_time.first_window": {
        "duration_s": 60.0, "in_rig_worst_lateness_ms": 0.7, "overruns": 0, "ticks": 60000,
        "tick_jitter_p99_ms_median_window": 0.02, "tick_jitter_p99_ms_worst_window": 0.05,
        "rig_cpu_percent_of_one_core": 25.0},
    "rig.wake_floor": {"scheduler": "SCHED_FIFO 50", "worst_lateness_ms": 0.3,
                       "lateness_p99_ms": 0.1, "late_over_2ms": 0},
    "rig.as_fast_as_possible": {"no_subscribers": {"x_real_time": 400.0},
                                "with_clock_follower": {"x_real_time": 150.0}},
    "rig.lockstep": {"events": {"median_control_steps_per_s": 2500.0},
                     "single_threaded": {"median_control_steps_per_s": 1800.0}},
    "rig.lockstep_floor": {"events": {"median_control_steps_per_s": 3000.0}},
    "rig.echo_floor": {"events": {"median_round_trips_per_s": 4000.0}},
    "rig.controller_1khz_inputs": {
        "events": {"median_controller_cpu_percent_of_one_core": 17.0},
        "single_threaded": {"median_controller_cpu_percent_of_one_core": 55.0}},
    "recorder.throughput": {
        "events/zstd": {"max_zero_loss_rate": 50000, "runs": [{"target_rate": 50000}]},
        "single_threaded/zstd": {"max_zero_loss_rate": 40000}},
    "recorder.rig_1khz": {
        "events": {"samples": [{"recorder_cpu_percent": 20.0}], "joint_states_lost": 0,
                   "joint_states_published": 60000, "messages_per_second": 8000.0,
                   "floor_bare_subscriber": {"subscriber_cpu_percent": 15.0}},
        "single_threaded": {"samples": [{"recorder_cpu_percent": 80.0}]}},
    "foxglove.default": {
        "one_reading_client": {"bridge_cpu_percent": 15.0},
        "plus_one_stalled_client": {"seconds": 60.0, "rss_growth_mb": 0.1,
                                    "reading_client_still_served": True}},
    "foxglove.max_rate_1khz": {"one_reading_client": {"bridge_cpu_percent": 36.0},
                               "plus_one_stalled_client": {"rss_growth_mb": 0.1}},
}


def _put(tree: dict, key: str, value) -> None:
    *parents, last = key.split(".")
    for part in parents:
        tree = tree.setdefault(part, {})
    tree[last] = value


def synthetic(quick: bool = False, **figures) -> dict:
    """A results document with FIGURES, then ``figures`` (dotted keys under ``results``,
    ``__`` for ``.``; None deletes) on top."""
    results: dict = {}
    for key, value in FIGURES.items():
        _put(results, key, copy.deepcopy(value))
    for key, value in figures.items():
        key = key.replace("__", ".")
        if value is None:
            *parents, last = key.split(".")
            tree = results
            for part in parents:
                tree = tree[part]
            del tree[last]
        else:
            _put(results, key, value)
    return {"schema": pt.SCHEMA, "quick": quick,
            "host": {"cpu_model": "Test CPU", "cores": 2, "machine": "x86_64",
                     "os": "Test OS", "kernel": "6.1", "python": "3.11.7", "numba": "0.60.0",
                     "rclpy": "7.1.6"},
            "run": {"quick": quick}, "results": results}


def _rows(text: str) -> dict[str, list[str]]:
    """The table's rows by their ``what`` cell (the second; the first in the headline)."""
    rows = {}
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("| bench ") \
                and not line.startswith("| what "):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            rows[cells[1] if cells[0].startswith("`") else cells[0]] = cells
    return rows


LOCKSTEP = "lockstep with a Python controller in another process, `events`"


def test_docs_performance_matches_the_results_file():
    run = subprocess.run([sys.executable, str(TOOL), "--check", "docs/performance.md"],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_headline_figures_head_docs_performance():
    """The headline block sits at the top of docs/performance.md, before the results table,
    and renders a small page's block in place, leaving the rest as it is; README.md carries
    no measured figures (it links to the page)."""
    results = pt.load()
    page = (ROOT / "docs" / "performance.md").read_text(encoding="utf-8")
    assert pt.render(page, results, [pt.HEADLINE_BLOCK]) == page
    assert page.index(f"<!-- BEGIN {pt.HEADLINE_BLOCK} -->") \
        < page.index(f"<!-- BEGIN {pt.RESULTS_BLOCK} -->")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "<!-- BEGIN" not in readme and "(docs/performance.md)" in readme
    snippet = ("# Performance\n\n<!-- BEGIN headline figures -->\nstale\n"
               "<!-- END headline figures -->\n\n## Next\n")
    out = pt.render(snippet, results, [pt.HEADLINE_BLOCK])
    assert out.startswith("# Performance\n\n<!-- BEGIN headline figures -->\n")
    assert out.endswith("<!-- END headline figures -->\n\n## Next\n")
    assert "stale" not in out
    assert results("host.cpu_model") in out
    assert 5 <= len(_rows(out)) <= 7
    assert pt.render(out, results, [pt.HEADLINE_BLOCK]) == out


def test_committed_results_file_describes_its_host_and_run():
    doc = pt.load().document
    for key in ("cpu_model", "cores", "machine", "os", "python", "load_average_at_start"):
        assert doc["host"].get(key) is not None, key
    for key in ("started_utc", "command", "quick"):
        assert doc["run"].get(key) is not None, key
    assert doc["quick"] == doc["run"]["quick"] == ("--quick" in doc["run"]["command"])
    assert doc["run"]["failed"] == []
    assert "floors" in doc and "executors" in doc["results"]


def test_targets_met_and_not_met():
    good = pt.results_table(pt.Results(synthetic()))
    assert _rows(good)[LOCKSTEP][-1] == "yes"
    assert "Host: Test CPU, 2 cores, x86_64, Test OS" in good
    assert "a full run" in good
    assert {cells[-1] for cells in _rows(good).values()} <= {"yes", "—"}
    slow = pt.results_table(pt.Results(synthetic(
        rig__lockstep__events__median_control_steps_per_s=1500.0)))
    row = _rows(slow)[LOCKSTEP]
    assert row[-1] == "**no**"
    assert row[3] == "**1,500/s**"
    assert "(the rig 0.50x of it)" in row[4]  # beside its floor of 3,000/s


def test_a_loss_fails_the_recorder_target_even_at_low_cpu():
    table = pt.results_table(pt.Results(synthetic(
        recorder__rig_1khz__events__joint_states_lost=3)))
    row = next(r for w, r in _rows(table).items() if w.startswith("recorder at the rig"))
    assert row[-1] == "**no**" and "3 of 60,000" in row[3]


def test_a_quick_run_is_labelled_and_its_small_map_has_no_verdict():
    table = pt.results_table(pt.Results(synthetic(quick=True, sweep__map__grid="10 x 10")))
    assert "a `--quick` run" in table
    row = next(r for w, r in _rows(table).items() if w.startswith("10 x 10 map"))
    assert row[-1] == "n/a (10 x 10 grid)"
    assert "`--quick` run" in pt.headline_table(pt.Results(synthetic(quick=True)))


def test_headline_rows_are_ratios_or_figures_beside_their_floor():
    block = pt.headline_table(pt.Results(synthetic()))
    rows = _rows(block)
    assert 5 <= len(rows) <= 7
    assert rows["lockstep with a Python controller in another process"][2] == \
        "0.83x the no-rig floor (3,000/s)"
    assert "Test CPU" in block and block.rstrip().endswith("every figure: below.")


def test_a_missing_figure_names_its_key():
    doc = synthetic(rig__lockstep_floor=None)
    with pytest.raises(pt.TableError, match=re.escape(
            "no results.rig.lockstep_floor.events.median_control_steps_per_s")):
        pt.results_table(pt.Results(doc))


def test_a_failed_bench_is_named_with_its_error():
    doc = synthetic(rig={"error": ["RuntimeError: rig did not start"], "exit": 1})
    with pytest.raises(pt.TableError, match="bench rig failed: RuntimeError: rig did not start"):
        pt.headline_table(pt.Results(doc))


def test_a_file_of_another_format_is_refused():
    with pytest.raises(pt.TableError, match="schema"):
        pt.Results({**synthetic(), "schema": 99})


def test_check_write_and_missing_marker(tmp_path, capsys):
    results = tmp_path / "results.json"
    results.write_text(json.dumps(synthetic()))
    page = tmp_path / "page.md"
    page.write_text("# P\n<!-- BEGIN results table -->\nold\n<!-- END results table -->\n")
    args = ["--results", str(results), str(page)]
    assert pt.main(["--check", *args]) == 1
    assert "page.md out of date" in capsys.readouterr().err
    assert "old" in page.read_text()
    assert pt.main(args) == 0
    assert pt.main(["--check", *args]) == 0
    assert "| `rig` | " + LOCKSTEP in page.read_text()
    page.write_text("# P\nno markers\n")
    assert pt.main(["--check", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "markers" in err
    with pytest.raises(pt.TableError, match="no '<!-- BEGIN headline figures -->'"):
        pt.render("text\n", pt.Results(synthetic()), [pt.HEADLINE_BLOCK])


def test_rendered_text_carries_no_date_or_load_average():
    """Dates and load averages stay in the results file; the Markdown names the host."""
    r = pt.load()
    text = pt.results_table(r) + pt.headline_table(r)
    assert not re.search(r"\b\d{4}-\d{2}-\d{2}\b", text)
    assert "load average" not in text.lower()


def test_a_case_the_physics_bench_lists_has_its_row_and_needs_its_figure():
    key = "physics.build_hold_regenerative_10_elements_1khz_drilling"
    listed = {"physics__targets": {"build_hold_regenerative_10_elements": 300}}
    what = "axial-torsional, 10 elements, surveyed build-and-hold well, delay, drilling, 1 kHz"
    assert what not in _rows(pt.results_table(pt.Results(synthetic())))
    rows = _rows(pt.results_table(pt.Results(synthetic(**listed, **{key.replace(".", "__"): {
        "median_x_real_time": 250.0, "min": 240.0, "repeats": 3}}))))
    assert rows[what][2:] == ["≥ 300x real time", "**250x**", "slowest of 3 runs 240x",
                              "**no**"]
    with pytest.raises(pt.TableError, match=re.escape(f"no results.{key}.median_x_real_time")):
        pt.results_table(pt.Results(synthetic(**listed)))
