"""Honest dependencies: every module the package imports is declared, and a venv holding
only what ``setup.py`` declares (and what those declare in turn) runs the executables."""

import ast
import os
import shutil
import signal
import subprocess
import sys
import time
import venv
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package
from packaging.requirements import Requirement

from drill_sim_ros.nodes.start import pip_name

from .distributions import closure, link_distribution, setup_kwargs

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "drill_sim_ros"
#: import name -> distribution name, where the two differ
DIST_OF = {"yaml": "pyyaml", "foxglove": "foxglove-sdk"}
#: ROS packages come from package.xml (a ROS install) or the `ros` extra (pip)
ROS_EXTRA = "ros"


def _imports() -> dict[str, Path]:
    """Top-level third-party modules imported anywhere in the package -> one file doing it."""
    found: dict[str, Path] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != "drill_sim_ros":
                    found.setdefault(top, path.relative_to(ROOT))
    return found


def _names(requirements) -> set[str]:
    return {Requirement(r).name.lower() for r in requirements}


def test_every_import_is_declared():
    kw = setup_kwargs()
    declared = _names(kw["install_requires"])
    extras = {name: _names(reqs) for name, reqs in kw["extras_require"].items()}
    ros = {d.name for d in parse_package(str(ROOT / "package.xml")).exec_depends}
    missing = []
    for module, where in _imports().items():
        if module in ros:
            continue  # a ROS package: package.xml names it, the `ros` extra brings it
        dist = DIST_OF.get(module, module).lower()
        if dist not in declared and not any(dist in names for names in extras.values()):
            missing.append(f"{module} (imported in {where})")
    assert not missing, "imported but not declared in setup.py: " + ", ".join(missing)
    # Every ROS package imported is an exec_depend, and the pip extra brings ROS itself.
    assert {m for m in _imports() if m in ros} >= {"rclpy", "std_msgs", "sensor_msgs"}
    assert "ros-jazzy-rclpy" in extras[ROS_EXTRA]


@pytest.fixture(scope="module")
def bare_venv(tmp_path_factory):
    """A venv with only the declared requirements (install_requires + the `ros` extra),
    taken from this environment's installed files, then `pip install .` without deps."""
    kw = setup_kwargs()
    wanted = [*kw["install_requires"], *kw["extras_require"][ROS_EXTRA]]
    prefix = tmp_path_factory.mktemp("bare") / "venv"
    venv.EnvBuilder(with_pip=False).create(prefix)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / \
        "site-packages"
    build_tools = ["setuptools", "wheel"]  # to build the package, not to run it
    for dist in closure(wanted + build_tools):
        link_distribution(dist, site, prefix)
    source = prefix.parent / "source"  # a copy, so that the build leaves no trace in ROOT
    for name in ("resource", "config", "launch", "foxglove", "drill_sim_ros"):
        shutil.copytree(ROOT / name, source / name,
                        ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("setup.py", "setup.cfg", "package.xml"):
        shutil.copy(ROOT / name, source / name)
    pip = [sys.executable, "-m", "pip", "--python", str(prefix / "bin" / "python")]
    subprocess.run([*pip, "install", "-q", "--no-deps", "--no-index", "--no-build-isolation",
                    str(source)], check=True, capture_output=True, timeout=600)
    check = subprocess.run([*pip, "check"], capture_output=True, text=True, timeout=120)
    assert check.returncode == 0, check.stdout + check.stderr
    return prefix


@pytest.mark.slow
def test_declared_requirements_run_drill_sim(bare_venv, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AMENT_PREFIX_PATH")}
    run = subprocess.run([str(bare_venv / "bin" / "drill-sim"), "simulate",
                          str(ROOT / "config" / "paper_table1.yaml"), "--duration", "2",
                          "--out", str(tmp_path / "bag")], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "bag" / "metadata.yaml").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("exe, ready", [("rig", "rig: lockstep"), ("recorder", "recording"),
                                        ("foxglove", "serving ws://"),
                                        ("wits", "serving WITS0")])
def test_declared_requirements_run_the_nodes(bare_venv, tmp_path, exe, ready):
    pytest.importorskip("rclpy")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AMENT_PREFIX_PATH")}
    args = {"rig": ["--ros-args", "-p", "lockstep:=true"],
            "recorder": ["--ros-args", "-p", f"output:={tmp_path / 'rec'}"],
            "foxglove": ["--ros-args", "-p", "port:=0"],
            "wits": ["--ros-args", "-p", "port:=0"]}[exe]
    log = tmp_path / "log.txt"
    with log.open("w") as out:
        proc = subprocess.Popen([str(bare_venv / "bin" / pip_name(exe)), *args], cwd=tmp_path,
                                env=env, stdout=out, stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + 300
            while ready not in log.read_text() and proc.poll() is None \
                    and time.monotonic() < deadline:
                time.sleep(0.1)
            assert ready in log.read_text(), log.read_text()
            proc.send_signal(signal.SIGINT)
            assert proc.wait(timeout=60) == 0, log.read_text()
        finally:
            if proc.poll() is None:
                proc.kill()
    assert "Traceback" not in log.read_text()
