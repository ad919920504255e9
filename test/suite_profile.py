"""Pytest plugin: the wall and CPU time of every test, per test and per folder.

Load it with ``-p test.suite_profile --suite-profile=OUT`` (``make test-profile`` does): at the
end of the run it writes ``OUT.json`` and ``OUT.md`` with the slowest tests and, per folder,
the number of tests, their wall time and their CPU time.

A test's wall time is the sum of its set-up, call and tear-down durations (s). Its CPU time
is user plus system time (s) of the test process over the same phases plus that of its child
processes that ended within them (``resource.getrusage`` of ``RUSAGE_SELF`` and
``RUSAGE_CHILDREN``), so a subprocess counts once it has been waited for. Under pytest-xdist
each worker measures its own tests and the controller adds them up: the folder's wall time is
then the time its tests took, not the run's elapsed time, which the summary gives separately.
"""

import json
import os
import resource
import time
from collections import defaultdict
from pathlib import Path

import pytest

SLOWEST = 10


def _cpu():
    """(self, children) user + system CPU time of this process, s."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime


def pytest_addoption(parser):
    parser.addoption(
        "--suite-profile",
        metavar="OUT",
        default=None,
        help="write OUT.json and OUT.md: the slowest tests and wall/CPU time per folder",
    )


def _measure(item):
    """Wrap one phase of a test: record its CPU time (self, children) on the item."""
    start = _cpu()
    yield
    end = _cpu()
    item.user_properties.append(
        ("suite_profile_cpu", (end[0] - start[0], end[1] - start[1]))
    )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    yield from _measure(item)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    yield from _measure(item)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_teardown(item):
    yield from _measure(item)


class Profile:
    """Adds up the reports of every phase of every test (on the controller under xdist)."""

    def __init__(self, out, rootdir):
        self.out = Path(out)
        self.rootdir = Path(rootdir)
        self.tests = {}
        self.start = time.monotonic()
        self.start_cpu = _cpu()

    def pytest_runtest_logreport(self, report):
        entry = self.tests.setdefault(
            report.nodeid,
            {"wall": 0.0, "cpu": 0.0, "cpu_children": 0.0, "outcome": "passed"},
        )
        entry["wall"] += report.duration
        cpu = [value for name, value in report.user_properties if name == "suite_profile_cpu"]
        phases = {"setup": 0, "call": 1, "teardown": 2}
        index = phases.get(report.when, 0)
        if index < len(cpu):
            entry["cpu"] += cpu[index][0]
            entry["cpu_children"] += cpu[index][1]
        if report.failed:
            entry["outcome"] = "failed"
        elif report.skipped and report.when != "teardown":
            entry["outcome"] = "skipped"

    def pytest_sessionfinish(self, session):
        wall = time.monotonic() - self.start
        end_cpu = _cpu()
        folders = defaultdict(lambda: {"tests": 0, "wall": 0.0, "cpu": 0.0})
        for nodeid, entry in self.tests.items():
            folder = str(Path(nodeid.split("::")[0]).parent)
            row = folders[folder]
            row["tests"] += 1
            row["wall"] += entry["wall"]
            row["cpu"] += entry["cpu"] + entry["cpu_children"]
        slowest = sorted(self.tests.items(), key=lambda kv: kv[1]["wall"], reverse=True)
        outcomes = defaultdict(int)
        for entry in self.tests.values():
            outcomes[entry["outcome"]] += 1
        summary = {
            "wall": wall,
            "cpu_controller": (end_cpu[0] - self.start_cpu[0]) + (end_cpu[1] - self.start_cpu[1]),
            "tests": len(self.tests),
            "outcomes": dict(outcomes),
            "workers": os.environ.get("PYTEST_XDIST_WORKER_COUNT", "0"),
            "load_average": os.getloadavg(),
        }
        data = {
            "summary": summary,
            "folders": dict(sorted(folders.items())),
            "tests": self.tests,
        }
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self.out.with_suffix(".json").write_text(json.dumps(data, indent=1) + "\n")
        self.out.with_suffix(".md").write_text(_markdown(summary, folders, slowest))


def _markdown(summary, folders, slowest):
    total = {"tests": 0, "wall": 0.0, "cpu": 0.0}
    lines = [
        f"Run: {summary['tests']} tests, {summary['wall']:.0f} s elapsed, "
        f"load average at the end {summary['load_average'][0]:.2f}.",
        "",
        "| folder | tests | wall (s) | CPU (s) |",
        "| --- | ---: | ---: | ---: |",
    ]
    for folder, row in sorted(folders.items()):
        lines.append(f"| `{folder}` | {row['tests']} | {row['wall']:.1f} | {row['cpu']:.1f} |")
        for key in total:
            total[key] += row[key]
    lines.append(f"| all | {total['tests']} | {total['wall']:.1f} | {total['cpu']:.1f} |")
    lines += ["", "| slowest tests | wall (s) | CPU (s) |", "| --- | ---: | ---: |"]
    for nodeid, entry in slowest[:SLOWEST]:
        cpu = entry["cpu"] + entry["cpu_children"]
        lines.append(f"| `{nodeid}` | {entry['wall']:.1f} | {cpu:.1f} |")
    return "\n".join(lines) + "\n"


def pytest_configure(config):
    out = config.getoption("--suite-profile")
    if out and not hasattr(config, "workerinput"):
        config.pluginmanager.register(Profile(out, config.rootpath), "suite_profile_report")
