"""A plain ``pip install .`` (no ROS 2, no ``ros`` extra) gives a working ``drill-sim
simulate``, whose bag rosbags reads and which holds what the dev venv writes; the node
executables say in one line that they need ROS 2.

The fresh venv gets its dependencies from this environment's installed files: each
distribution that ``install_requires`` pulls in (transitively, by the distributions' own
metadata) is linked in file by file, so the venv holds what PyPI would give it and nothing
else, ROS 2 included. ``pip install .`` then resolves ``install_requires`` against them with
``--no-index``: a dependency missing from ``setup.py`` fails the install, or the run. Doing
it this way needs no network (``make test`` runs in a private network namespace) and keeps
the test within a minute or so.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from collections import Counter
from pathlib import Path

import pytest

from drill_sim_ros import catalogue
from drill_sim_ros.nodes.start import NODES, pip_name

from .distributions import closure, link_distribution, setup_kwargs

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
PAPER = "config/paper_table1.yaml"
DURATION, RECORD_RATE = 5, 100  # the CLI's default record rate, Hz
#: What is left out of the source copy when ROOT is not a git checkout.
NOT_SOURCE = (".git", ".venv", "build", "install", "log", "demo_output", "*.egg-info",
              "__pycache__", ".pytest_cache", ".hypothesis")


def _env() -> dict[str, str]:
    """This environment without what would point a process at ROS or at the dev venv."""
    drop = ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "AMENT_PREFIX_PATH",
            "COLCON_PREFIX_PATH", "CMAKE_PREFIX_PATH")
    return {k: v for k, v in os.environ.items() if k not in drop}


def _copy_source(dest: Path) -> None:
    """The working tree's files (tracked and untracked, not ignored), so the build leaves
    nothing in ROOT."""
    listed = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z", "--cached", "--others",
                             "--exclude-standard"], capture_output=True, timeout=60)
    if listed.returncode != 0:
        shutil.copytree(ROOT, dest, ignore=shutil.ignore_patterns(*NOT_SOURCE))
        return
    for name in filter(None, listed.stdout.decode().split("\0")):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """(venv prefix, source copy): a fresh venv after ``pip install .`` of the source."""
    base = tmp_path_factory.mktemp("pip")
    prefix, source = base / "venv", base / "source"
    _copy_source(source)
    venv.EnvBuilder(with_pip=False).create(prefix)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / \
        "site-packages"
    build_tools = ["setuptools", "wheel"]  # what pip builds the wheel with
    for dist in closure([*setup_kwargs()["install_requires"], *build_tools]):
        link_distribution(dist, site, prefix)
    pip = [sys.executable, "-m", "pip", "--python", str(prefix / "bin" / "python"),
           "--disable-pip-version-check"]
    run = subprocess.run([*pip, "install", "--no-index", "--no-build-isolation", "."],
                         cwd=source, env=_env(), capture_output=True, text=True, timeout=280)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    check = subprocess.run([*pip, "check"], env=_env(), capture_output=True, text=True,
                           timeout=120)
    assert check.returncode == 0, check.stdout + check.stderr
    return prefix, source


def _python(prefix: Path, code: str) -> str:
    run = subprocess.run([str(prefix / "bin" / "python"), "-c", code], env=_env(),
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return run.stdout.strip()


def test_the_venv_has_no_ros(installed):
    prefix, _ = installed
    assert not (prefix / "share" / "std_msgs").exists()
    assert _python(prefix, "import importlib.util as u; print(u.find_spec('rclpy'))") == "None"
    # so the definitions drill-sim writes are the carried ones, installed with the package
    found = _python(prefix, "from drill_sim_ros.bag import msgdefs; "
                            "print(msgdefs.installed_file('std_msgs/msg/Float64'), "
                            "sorted(msgdefs.CARRIED.glob('*/msg/*.*')) != [])")
    assert found == "None True"


def _simulate(command: list[str], cwd: Path, out: Path) -> None:
    run = subprocess.run([*command, "simulate", PAPER, "--duration", str(DURATION),
                          "--out", str(out)], cwd=cwd, env=_env(), capture_output=True,
                         text=True, timeout=280)
    assert run.returncode == 0, run.stderr
    assert f"{(DURATION * RECORD_RATE + 1) * 7} messages" in run.stdout, run.stdout


def _contents(bag: Path):
    """Schemas, channels (with their metadata: QoS, type hash) and messages of a bag."""
    from mcap.reader import make_reader

    (path,) = bag.glob("*.mcap")
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = [(c.topic, m.log_time, m.publish_time, m.data)
                    for _, c, m in reader.iter_messages()]
    schemas = sorted((s.name, s.encoding, s.data) for s in summary.schemas.values())
    channels = sorted((c.topic, c.message_encoding, sorted(c.metadata.items()))
                      for c in summary.channels.values())
    return schemas, channels, messages


def test_drill_sim_simulate_writes_a_bag_rosbags_reads(installed, tmp_path):
    from rosbags.highlevel import AnyReader

    prefix, source = installed
    bag = tmp_path / "BAG"
    _simulate([str(prefix / "bin" / "drill-sim")], source, bag)

    rows = DURATION * RECORD_RATE + 1  # t = 0 and every 10 ms
    expected = {"/" + name: catalogue.FLOAT64 for name in catalogue.SCALAR_TOPICS}
    expected["/joint_states"] = catalogue.JOINT_STATE
    counts, last = Counter(), None
    with AnyReader([bag]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == expected
        for conn, _, raw in reader.messages():
            counts[conn.topic] += 1
            message = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/joint_states":
                last = message
    assert counts == {topic: rows for topic in expected}
    assert list(last.name) == list(catalogue.JOINT_NAMES)
    assert (last.header.stamp.sec, last.header.stamp.nanosec) == (DURATION, 0)

    # the same schemas, type hashes, QoS and messages as the dev venv (with ROS 2) writes
    reference = tmp_path / "reference"
    _simulate([sys.executable, "-m", "drill_sim_ros.cli"], ROOT, reference)
    assert _contents(bag) == _contents(reference)


def test_pip_puts_only_prefixed_executables_on_the_path(installed):
    prefix, _ = installed
    scripts = {p.name for p in (prefix / "bin").iterdir()}
    assert {"drill-sim", *map(pip_name, NODES)} <= scripts
    assert not scripts & set(NODES)  # no generic `rig`, `controller`, ...


@pytest.mark.parametrize("exe", NODES)
def test_node_executables_say_they_need_ros(installed, exe):
    prefix, _ = installed
    run = subprocess.run([str(prefix / "bin" / pip_name(exe))], env=_env(), capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "ROS 2" in lines[0], run.stderr
    assert run.stdout == ""
