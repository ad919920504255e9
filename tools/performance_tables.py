#!/usr/bin/env python3
"""Write the performance tables from the committed bench results file.

    python tools/performance_tables.py                 # rewrite docs/performance.md
    python tools/performance_tables.py --check         # exit 1 if it is out of date
    python tools/performance_tables.py [--check] FILE  # only FILE

The results file is what ``make bench`` (``bench/run_all.py``) writes:
``bench/results/latest.json``. Two blocks are generated from it:

- ``<!-- BEGIN headline figures -->`` ... ``<!-- END headline figures -->`` at the top of
  docs/performance.md: a few headline figures, each with what it is measured against and
  the host named;
- ``<!-- BEGIN results table -->`` ... ``<!-- END results table -->`` further down: every
  figure the project has a target for, the target, the figure, the floor or comparison
  measured beside it in the same run, and whether the target is met, under a line naming the
  host.

A figure the table needs and the file lacks (a bench that failed or did not run) is an error
naming the key, never a blank cell. Exit status: 0 written or up to date, 1 out of date
(``--check``), 2 an error (a missing marker, a missing figure).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results" / "latest.json"
DOC = ROOT / "docs" / "performance.md"
#: The results file's format this script reads (``bench/run_all.py``'s ``SCHEMA``).
SCHEMA = 1
RESULTS_BLOCK, HEADLINE_BLOCK = "results table", "headline figures"


class TableError(Exception):
    """A table cannot be rendered: a figure or a marker is missing. One line of text."""


class Results:
    """The results document, read by dotted key (``"rig.lockstep.events.median_..."``; an
    integer part indexes a list). A missing or null figure raises a TableError naming it and,
    when its bench failed, the bench's error."""

    def __init__(self, document: dict, source: str = "results") -> None:
        if not isinstance(document, dict):
            raise TableError(f"{source}: not a JSON object")
        if document.get("schema") != SCHEMA:
            raise TableError(f"{source}: schema {document.get('schema')!r}, "
                             f"this script reads {SCHEMA}")
        for part in ("host", "run", "results"):
            if not isinstance(document.get(part), dict):
                raise TableError(f"{source}: no '{part}' object")
        self.document, self.source = document, source

    def __call__(self, key: str):
        tree = self.document
        for part in key.split("."):
            if isinstance(tree, list) and re.fullmatch(r"-?\d+", part):
                index = int(part)
                tree = tree[index] if -len(tree) <= index < len(tree) else None
            else:
                tree = tree.get(part) if isinstance(tree, dict) else None
            if tree is None:
                raise TableError(f"{self.source}: no {key}{self._why(key)}")
        return tree

    def _why(self, key: str) -> str:
        parts = key.split(".")
        if parts[0] == "results" and len(parts) > 1:
            bench = self.document["results"].get(parts[1])
            if isinstance(bench, dict) and "error" in bench:
                return f" (bench {parts[1]} failed: {' / '.join(map(str, bench['error']))})"
            if bench is None:
                return f" (bench {parts[1]} did not run)"
        return ""

    def listed(self, key: str) -> bool:
        """Whether ``key`` (dotted) is in the file, without raising."""
        try:
            self(key)
        except TableError:
            return False
        return True

    @property
    def quick(self) -> bool:
        return bool(self.document.get("quick"))


def load(path: Path = RESULTS) -> Results:
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TableError(f"{_rel(path)}: no such file (make bench writes it)") from None
    except json.JSONDecodeError as exc:
        raise TableError(f"{_rel(path)}: not JSON ({exc})") from None
    return Results(document, _rel(path))


def _rel(path: Path) -> str:
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


# Formats: one per kind of figure, so that a figure reads the same in every row.
def times(x: float) -> str:
    return f"{x:,.0f}x" if x >= 100 else f"{x:,.1f}x"


def ratio(x: float) -> str:
    return f"{x:.2f}x"


def ms(x: float) -> str:
    return f"{x:.2f} ms"


def pct(x: float) -> str:
    return f"{x:.1f} %"


def per_s(x: float) -> str:
    return f"{x:,.0f}/s"


def ns(x: float) -> str:
    return f"{x:.1f} ns"


def met(ok: bool) -> str:
    return "yes" if ok else "**no**"


Row = tuple[str, str, str, str, str]  # what, target, measured, floor or comparison, met


def _physics(r: Results) -> list[Row]:
    rows = []
    cases = (
        ("paper case, `RigModel.run`, 1 kHz, no recording", "paper_case_1khz_no_recording",
         500),
        ("the same with a 100 Hz bag (zstd)", "paper_case_1khz_100hz_bag", 200),
        ("50-element geometry chain, 1 kHz", "geometry_50_elements_1khz", 50),
        ("axial-torsional, 2 nodes, drilling, 1 kHz", "axial_torsional_2_nodes_1khz_drilling",
         500),
        ("axial-torsional, 50 elements, drilling, 1 kHz",
         "axial_torsional_50_elements_1khz_drilling", 50),
    )
    # Cases the physics bench lists in its "targets" (name there, key, target): a results
    # file whose bench lists a case has its row, and its figure is then required.
    listed = (
        ("axial-torsional, 10 elements, vertical well, drilling, 1 kHz",
         "vertical_10_elements", "vertical_10_elements_1khz_drilling", 300),
        ("the same with the regenerative delay", "vertical_regenerative_10_elements",
         "vertical_regenerative_10_elements_1khz_drilling", 300),
        ("axial-torsional, 10 elements, surveyed build-and-hold well, delay, drilling, 1 kHz",
         "build_hold_regenerative_10_elements",
         "build_hold_regenerative_10_elements_1khz_drilling", 300),
        ("axial-torsional, 10 elements, pumps and mud motor, drilling, 1 kHz",
         "motor_10_elements", "motor_10_elements_1khz_drilling", 300),
    )
    cases += tuple((what, key, target) for what, name, key, target in listed
                   if r.listed(f"results.physics.targets.{name}"))
    for what, key, target in cases:
        base = f"results.physics.{key}"
        median = r(f"{base}.median_x_real_time")
        rows.append((what, f"≥ {target}x real time", f"**{times(median)}**",
                     f"slowest of {r(f'{base}.repeats')} runs {times(r(f'{base}.min'))}",
                     met(median >= target)))
    base = "results.physics.one_hour_100hz_bag_memory"
    peak, sim = r(f"{base}.peak_rss_mib"), r(f"{base}.sim_seconds")
    rows.append((f"peak RSS of a {sim / 60:.0f}-minute simulated run with a 100 Hz bag",
                 "< 300 MiB for one hour", f"**{peak:.0f} MiB**",
                 f"{r(f'{base}.rss_mib_at_600s'):.0f} MiB after 10 minutes, "
                 f"{r(f'{base}.rss_mib_at_end'):.0f} MiB at the end", met(peak < 300)))
    return rows


def _sweep(r: Results) -> list[Row]:
    kernel = "results.sweep.batch_kernel_paper_case_1khz"
    least = "results.sweep.step_floor_paper_case_1khz"
    pair = r(f"{kernel}.pair_of_paper_cases.median_x_real_time")
    pair_ns = r(f"{kernel}.pair_of_paper_cases.ns_per_case_step")
    minimal = r(f"{least}.minimal_rk4.median_ns_per_step")
    rows: list[Row] = [
        ("batch path, two paper cases as a pair, 1 kHz, per core", "≥ 10,000x real time",
         f"**{times(pair)}** ({ns(pair_ns)} per case-step)",
         f"minimal RK4 step {ns(minimal)}, register step "
         f"{ns(r(f'{least}.register_step.median_ns_per_step'))}: the pair's case-step takes "
         f"{pair_ns / minimal:.2f}x the minimal step", met(pair >= 10_000)),
        ("batch path, one paper case alone", "",
         times(r(f"{kernel}.one_case.median_x_real_time")),
         f"paired with the rig at 45 rad/s "
         f"{times(r(f'{kernel}.paper_with_45_rad_s.median_x_real_time'))}", ""),
    ]
    m = "results.sweep.map"
    grid, pool = r(f"{m}.grid"), r(f"{m}.pool_2.median_wall_s")
    full = grid == "50 x 50"
    rows.append((f"{grid} map of 120 s cases, local pool of 2, end to end",
                 "< 60 s for 50 x 50",
                 f"**{pool:.1f} s** ({r(f'{m}.pool_2.cases_per_s'):.0f} cases/s)",
                 f"run phase {r(f'{m}.pool_2.median_run_phase_s'):.1f} s; 1 worker "
                 f"{r(f'{m}.pool_1.median_wall_s'):.1f} s ({ratio(r(f'{m}.pool_scaling_1_to_2'))}"
                 f" from 1 to 2)", met(pool < 60) if full else f"n/a ({grid} grid)"))
    dask = r(f"{m}.dask_2_over_pool_2")
    rows.append(("the same map on a Dask `LocalCluster` of 2, over the pool's wall time",
                 "≤ 1.15x", f"**{ratio(dask)}** ({r(f'{m}.dask_2.median_wall_s'):.1f} s)",
                 "runs one after the other: median "
                 f"{ratio(r(f'{m}.dask_2_over_pool_2_paired.median'))}; "
                 f"1 worker to 2: {ratio(r(f'{m}.dask_scaling_1_to_2'))}", met(dask <= 1.15)))
    return rows


def _rig(r: Results) -> list[Row]:
    rt, wake = "results.rig.real_time.first_window", "results.rig.wake_floor"
    late = r(f"{rt}.in_rig_worst_lateness_ms")
    jitter = r(f"{rt}.tick_jitter_p99_ms_median_window")
    cpu = r(f"{rt}.rig_cpu_percent_of_one_core")
    fast = r("results.rig.as_fast_as_possible.no_subscribers.x_real_time")
    rows: list[Row] = [
        (f"rig in real time, 1 kHz steps and publishing, {r(f'{rt}.duration_s'):.0f} s: "
         "worst lateness of sim time behind wall time", "< 2 ms",
         f"**{ms(late)}**, {r(f'{rt}.overruns')} overruns in {r(f'{rt}.ticks'):,} ticks",
         f"a bare 1 ms wake-up loop ({r(f'{wake}.scheduler')}): worst "
         f"{ms(r(f'{wake}.worst_lateness_ms'))}, {r(f'{wake}.late_over_2ms')} wake-ups over "
         "2 ms late", met(late < 2.0)),
        ("the same: tick jitter p99 (median 1 s window)", "< 0.5 ms", f"**{ms(jitter)}**",
         f"worst window {ms(r(f'{rt}.tick_jitter_p99_ms_worst_window'))}; bare loop p99 "
         f"lateness {ms(r(f'{wake}.lateness_p99_ms'))}", met(jitter < 0.5)),
        ("the same: rig CPU", "< 50 % of a core", f"**{pct(cpu)}**", "", met(cpu < 50.0)),
        ("`real_time_factor: 0`, 100 Hz output", "≥ 50x real time", f"**{times(fast)}**",
         "with a `/clock` follower "
         f"{times(r('results.rig.as_fast_as_possible.with_clock_follower.x_real_time'))}",
         met(fast >= 50.0)),
    ]
    lock = r("results.rig.lockstep.events.median_control_steps_per_s")
    floor = r("results.rig.lockstep_floor.events.median_control_steps_per_s")
    single = r("results.rig.lockstep.single_threaded.median_control_steps_per_s")
    rows.append((
        "lockstep with a Python controller in another process, `events`",
        "≥ 2,000 control steps/s", f"**{per_s(lock)}**",
        f"`lockstep_floor` {per_s(floor)} (the rig {lock / floor:.2f}x of it); `echo_floor` "
        f"{r('results.rig.echo_floor.events.median_round_trips_per_s'):,.0f} round trips/s; "
        f"`single_threaded` {per_s(single)}",
        met(lock >= 2000.0)))
    ctl = "results.rig.controller_1khz_inputs"
    rows.append(("controller node CPU, three inputs at 1 kHz each, `events`", "",
                 f"{pct(r(f'{ctl}.events.median_controller_cpu_percent_of_one_core'))}",
                 "`single_threaded` "
                 f"{pct(r(f'{ctl}.single_threaded.median_controller_cpu_percent_of_one_core'))}",
                 ""))
    return rows


def _recorder(r: Results) -> list[Row]:
    tp = "results.recorder.throughput"
    rate = r(f"{tp}.events/zstd.max_zero_loss_rate")
    tried = max((run["target_rate"] for run in r(f"{tp}.events/zstd.runs")
                 if "target_rate" in run), default=0)
    bag = "results.recorder.rig_1khz.events"
    cpu = r(f"{bag}.samples.-1.recorder_cpu_percent")
    lost, published = r(f"{bag}.joint_states_lost"), r(f"{bag}.joint_states_published")
    bare = r(f"{bag}.floor_bare_subscriber.subscriber_cpu_percent")
    return [
        ("recorder, reliable Float64 from another process, zero loss, `events`, zstd",
         "≥ 40,000/s", f"**{per_s(rate)}** (highest rate tried {per_s(tried)})",
         f"`single_threaded` {per_s(r(f'{tp}.single_threaded/zstd.max_zero_loss_rate'))}",
         met(rate >= 40_000)),
        (f"recorder at the rig's full output ({r(f'{bag}.messages_per_second'):,.0f} messages/s), "
         "`events`", "≤ 35 % CPU, zero loss",
         f"**{pct(cpu)}**, {lost:,} of {published:,} `/joint_states` lost",
         f"bare subscriber {pct(bare)}; `single_threaded` recorder "
         f"{pct(r('results.recorder.rig_1khz.single_threaded.samples.-1.recorder_cpu_percent'))}",
         met(cpu <= 35.0 and lost == 0)),
    ]


def _foxglove(r: Results) -> list[Row]:
    base = "results.foxglove.default"
    cpu = r(f"{base}.one_reading_client.bridge_cpu_percent")
    stall = f"{base}.plus_one_stalled_client"
    growth, served = r(f"{stall}.rss_growth_mb"), r(f"{stall}.reading_client_still_served")
    return [
        ("Foxglove bridge, defaults (50 Hz per topic), one client on every channel",
         "< 30 % CPU", f"**{pct(cpu)}**",
         "`max_rate_hz: 1000` "
         f"{pct(r('results.foxglove.max_rate_1khz.one_reading_client.bridge_cpu_percent'))}",
         met(cpu < 30.0)),
        (f"the same plus a client that stops reading, {r(f'{stall}.seconds'):.0f} s",
         "RSS flat (< 2 MB growth), reading client served",
         f"**{growth:+.1f} MB**, reading client {'served' if served else '**not served**'}",
         "`max_rate_hz: 1000`: "
         f"{r('results.foxglove.max_rate_1khz.plus_one_stalled_client.rss_growth_mb'):+.1f} MB",
         met(growth < 2.0 and bool(served))),
    ]


def _sensors(r: Results) -> list[Row]:
    """The rig's instruments against none (a results file from before bench_sensors has no row)."""
    base = "results.sensors.presets"
    if not r.listed(f"{base}.drilling_motor.ratio_on_over_off"):
        return []
    motor, paper = (r(f"{base}.{name}.ratio_on_over_off") for name in ("drilling_motor",
                                                                        "paper"))
    return [
        ("rig at 1 kHz with `sensors.enabled`, CPU against without, "
         "`config/drilling_motor.yaml` (every channel)", "≤ 1.10x",
         f"**{ratio(motor)}** ({pct(r(f'{base}.drilling_motor.rig_cpu_percent_sensors_on'))}"
         f" against {pct(r(f'{base}.drilling_motor.rig_cpu_percent_sensors_off'))})",
         f"paper case {ratio(paper)}", met(motor <= 1.10 and paper <= 1.10)),
    ]


SECTIONS: tuple[tuple[str, Callable[[Results], list[Row]]], ...] = (
    ("physics", _physics), ("sweep", _sweep), ("rig", _rig), ("sensors", _sensors),
    ("recorder", _recorder), ("foxglove", _foxglove))


def host_line(r: Results) -> str:
    """The host and the kind of run, from the file (its start time and load average stay in
    the file)."""
    h = r("host")
    parts = [str(r("host.cpu_model")), f"{r('host.cores')} cores", str(r("host.machine")),
             str(r("host.os")), f"Linux {h['kernel']}" if h.get("kernel") else None,
             f"Python {r('host.python')}",
             f"numba {h['numba']}" if h.get("numba") else None,
             f"rclpy {h['rclpy']}" if h.get("rclpy") else None]
    kind = "a `--quick` run" if r.quick else "a full run"
    return (f"Host: {', '.join(p for p in parts if p)}; {kind} of `bench/run_all.py`, "
            f"`{r.source}`.")


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def results_table(r: Results) -> str:
    """docs/performance.md's block: the host line and one row per figure."""
    lines = [host_line(r), "",
             "| bench | what | target | measured | floor or comparison, same run | met |",
             "|---|---|---|---|---|---|"]
    for name, rows in SECTIONS:
        for what, target, measured, beside, ok in rows(r):
            lines.append("| " + " | ".join(_cell(c) for c in (
                f"`{name}`", what, target or "—", measured, beside or "—", ok or "—")) + " |")
    return "\n".join(lines) + "\n"


def headline_table(r: Results) -> str:
    """The headline block: six figures, each beside what it is measured against."""
    g = r
    kernel = "results.sweep.batch_kernel_paper_case_1khz.pair_of_paper_cases"
    minimal = g("results.sweep.step_floor_paper_case_1khz.minimal_rk4.median_ns_per_step")
    lock = g("results.rig.lockstep.events.median_control_steps_per_s")
    floor = g("results.rig.lockstep_floor.events.median_control_steps_per_s")
    bag = "results.recorder.rig_1khz.events"
    rt = "results.rig.real_time.first_window"
    rows = [
        ("offline paper case, 1 kHz steps",
         f"**{times(g('results.physics.paper_case_1khz_no_recording.median_x_real_time'))}** "
         "real time",
         f"{times(g('results.physics.paper_case_1khz_100hz_bag.median_x_real_time'))} "
         "with a 100 Hz bag"),
        ("sweep batch path, per core",
         f"**{times(g(f'{kernel}.median_x_real_time'))}** real time",
         f"a case-step takes {g(f'{kernel}.ns_per_case_step') / minimal:.2f}x the minimal "
         "RK4 step"),
        ("stability map on Dask against the local pool (2 workers each)",
         f"**{ratio(g('results.sweep.map.dask_2_over_pool_2'))}** the wall time",
         f"{g('results.sweep.map.grid')} map, pool "
         f"{g('results.sweep.map.pool_2.median_wall_s'):.1f} s"),
        ("lockstep with a Python controller in another process",
         f"**{per_s(lock)}** control steps", f"{lock / floor:.2f}x the no-rig floor "
         f"({per_s(floor)})"),
        ("recorder at the rig's full output",
         f"**{pct(g(f'{bag}.samples.-1.recorder_cpu_percent'))}** of a core, "
         f"{g(f'{bag}.joint_states_lost'):,} lost",
         f"a bare subscriber {pct(g(f'{bag}.floor_bare_subscriber.subscriber_cpu_percent'))}"),
        ("real-time rig at 1 kHz, worst lateness",
         f"**{ms(g(f'{rt}.in_rig_worst_lateness_ms'))}**",
         f"a bare 1 ms wake-up loop {ms(g('results.rig.wake_floor.worst_lateness_ms'))}"),
    ]
    lines = ["| what | figure | beside it, same run |", "|---|---|---|"]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    h = g("host")
    kind = "`--quick` run" if r.quick else "full run"
    lines += ["", f"One {kind} of `bench/run_all.py` on {g('host.cpu_model')}, "
              f"{h.get('cores')} cores, {g('host.os')}, Python {g('host.python')}: figures "
              "move with the host, ratios to their floors much less. Method, targets and "
              "every figure: below."]
    return "\n".join(lines) + "\n"


BLOCKS: dict[str, Callable[[Results], str]] = {RESULTS_BLOCK: results_table,
                                                HEADLINE_BLOCK: headline_table}
#: The blocks each known file must hold; another file given on the command line gets the
#: blocks whose markers it has.
REQUIRED = {DOC: (HEADLINE_BLOCK, RESULTS_BLOCK)}


def _pattern(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- BEGIN {name} -->\n)(.*?)(<!-- END {name} -->)", re.S)


def render(text: str, r: Results, blocks, where: str = "text") -> str:
    """``text`` with each of ``blocks`` (names) replaced by its rendering of ``r``."""
    for name in blocks:
        pattern = _pattern(name)
        if not pattern.search(text):
            raise TableError(f"{where}: no '<!-- BEGIN {name} -->' ... "
                             f"'<!-- END {name} -->' markers")
        block = BLOCKS[name](r)
        text = pattern.sub(lambda m, b=block: m[1] + b + m[3], text)
    return text


def blocks_for(path: Path, text: str) -> tuple[str, ...]:
    known = REQUIRED.get(Path(path).resolve())
    if known is not None:
        return known
    found = tuple(n for n in BLOCKS if f"<!-- BEGIN {n} -->" in text)
    if not found:
        raise TableError(f"{_rel(path)}: none of the markers "
                         + ", ".join(f"'<!-- BEGIN {n} -->'" for n in BLOCKS))
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    parser.add_argument("--results", type=Path, default=RESULTS, help="the results file")
    parser.add_argument("files", nargs="*", type=Path,
                        help="files to render (default: docs/performance.md)")
    args = parser.parse_args(argv)
    files = args.files or [DOC]
    try:
        r = load(args.results)
        stale = []
        for path in files:
            try:
                text = path.read_text(encoding="utf-8")
            except FileNotFoundError:
                raise TableError(f"{_rel(path)}: no such file") from None
            new = render(text, r, blocks_for(path, text), _rel(path))
            if new != text:
                if args.check:
                    stale.append(_rel(path))
                else:
                    path.write_text(new, encoding="utf-8")
    except TableError as exc:
        print(f"performance_tables: {exc}", file=sys.stderr)
        return 2
    if stale:
        print(f"performance_tables: {', '.join(stale)} out of date with {r.source}: run "
              "python tools/performance_tables.py", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
