"""Packaging: package.xml is a valid format-3 manifest (else colcon silently builds plain
Python), setup.cfg puts executables where `ros2 run` looks, data files are installed; pip's
route names the node executables ``drill-sim-NAME``, colcon's the short ``NAME``."""

import ast
import configparser
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

from drill_sim_ros import nodes
from drill_sim_ros.nodes import start
from drill_sim_ros.nodes.start import NODES, pip_name

ROOT = Path(__file__).resolve().parents[2]


def test_package_xml_parses_and_validates():
    pkg = parse_package(str(ROOT / "package.xml"))
    pkg.validate()
    assert pkg.name == "drill_sim_ros"
    assert pkg.package_format == 3
    assert pkg.get_build_type() == "ament_python"
    deps = {d.name for d in pkg.exec_depends}
    assert {"rclpy", "std_msgs", "sensor_msgs", "std_srvs", "rosgraph_msgs",
            "diagnostic_msgs"} <= deps


def test_setup_cfg_installs_scripts_under_lib():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert cfg["develop"]["script_dir"] == "$base/lib/drill_sim_ros"
    assert cfg["install"]["install_scripts"] == "$base/lib/drill_sim_ros"


def test_marker_and_presets_exist():
    assert (ROOT / "resource" / "drill_sim_ros").is_file()
    assert {p.name for p in (ROOT / "config").glob("*.yaml")} >= {
        "paper_table1.yaml", "paper_geometry.yaml"}
    text = (ROOT / "setup.py").read_text()
    assert (ROOT / "foxglove" / "drill_sim_ros.json").is_file()
    assert '(f"share/{PACKAGE}/foxglove", glob("foxglove/*.json"))' in text


def test_the_nodes_are_the_node_modules_and_their_entry_points():
    """start.NODES: every module of drill_sim_ros/nodes with a ``main``, each with an entry
    function of its name, and each listed with its executable in the package's docstring."""
    with_main = {path.stem for path in (ROOT / "drill_sim_ros" / "nodes").glob("*.py")
                 if any(isinstance(f, ast.FunctionDef) and f.name == "main"
                        for f in ast.parse(path.read_text()).body)}
    assert set(NODES) == with_main
    assert all(callable(getattr(start, node, None)) for node in NODES)
    listed = [(line.split("`")[1], line.rsplit("``", 2)[1])  # (:mod:`.NAME`, (``EXE``))
              for line in nodes.__doc__.splitlines() if line.endswith("``)")]
    assert listed == [(f".{node}", node) for node in NODES]


def test_the_nodes_page_names_each_node_by_both_routes():
    """docs/nodes.md's first table: every node, its ``ros2 run`` and its pip name."""
    text = (ROOT / "docs" / "nodes.md").read_text(encoding="utf-8")
    rows = [line.split(" | ") for line in text.split("\n\n")[2].splitlines()[2:]]
    assert [(r[0], r[1], r[2]) for r in rows] == [
        (f"| `{n}`", f"`ros2 run drill_sim_ros {n}`", f"`{pip_name(n)}`") for n in NODES]


def test_pip_metadata_puts_prefixed_executables_on_the_path():
    """The console scripts of the installed metadata (what pip writes into bin/): drill-sim
    and drill-sim-NAME per node, no generic names such as ``rig``."""
    scripts = {ep.name: ep.value for ep in metadata.distribution("drill_sim_ros").entry_points
               if ep.group == "console_scripts"}
    assert scripts == {"drill-sim": "drill_sim_ros.cli:main",
                       **{pip_name(n): f"drill_sim_ros.nodes.start:{n}" for n in NODES}}
    bin_dir = Path(sys.executable).parent
    assert all((bin_dir / pip_name(n)).is_file() for n in NODES)


@pytest.mark.slow
@pytest.mark.parametrize("symlink", [False, True], ids=["install", "symlink-install"])
def test_colcon_installs_the_short_names_ros2_run_looks_for(tmp_path, symlink):
    """colcon (``setup.py install``, or ``develop`` with --symlink-install) writes the node
    executables as lib/drill_sim_ros/NAME, beside drill-sim, and nothing into bin/."""
    run = subprocess.run([sys.executable, "-m", "colcon", "--log-base", str(tmp_path / "log"),
                          "build", "--paths", str(ROOT), "--build-base", str(tmp_path / "build"),
                          "--install-base", str(tmp_path / "install"),
                          *(["--symlink-install"] if symlink else [])],
                         cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    prefix = tmp_path / "install" / "drill_sim_ros"
    lib = prefix / "lib" / "drill_sim_ros"
    assert {p.name for p in lib.iterdir()} == {"drill-sim", *NODES}
    assert not (prefix / "bin").exists()
    for node in NODES:  # each runs its own entry point
        assert f"'console_scripts', '{pip_name(node)}'" in (lib / node).read_text()


def test_parameter_tables_match_the_code():
    """docs/parameters.md's rig and controller tables are generated from the parameter specs."""
    import subprocess
    import sys

    run = subprocess.run([sys.executable, str(ROOT / "tools" / "parameter_tables.py"), "--check"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
