"""launch/rig_demo.launch.py: parses, and names the three executables and their parameters
(the ``launch`` package is not on PyPI, so it is not run here)."""

import ast
from pathlib import Path

from drill_sim_ros.nodes.start import NODES

LAUNCH = Path(__file__).resolve().parents[2] / "launch" / "rig_demo.launch.py"


def _nodes(tree):
    for call in ast.walk(tree):
        if isinstance(call, ast.Call) and getattr(call.func, "id", None) == "Node":
            yield {k.arg: k.value for k in call.keywords}


def test_launch_file_compiles_and_defines_generate_launch_description():
    source = LAUNCH.read_text()
    compile(source, str(LAUNCH), "exec")
    tree = ast.parse(source)
    names = {f.name for f in tree.body if isinstance(f, ast.FunctionDef)}
    assert "generate_launch_description" in names


def test_launch_file_starts_rig_controller_recorder():
    nodes = list(_nodes(ast.parse(LAUNCH.read_text())))
    executables = {ast.literal_eval(n["executable"]) for n in nodes}
    assert executables == {"rig", "controller", "recorder"}
    assert {ast.literal_eval(n["package"]) for n in nodes} == {"drill_sim_ros"}
    controller = next(n for n in nodes if ast.literal_eval(n["executable"]) == "controller")
    assert "use_sim_time" in ast.unparse(controller["parameters"])


def test_launch_executables_are_the_ament_names():
    """launch_ros finds executables as ``ros2 run`` does, under lib/drill_sim_ros by their
    short names (test_package.py checks that colcon installs them there)."""
    nodes = list(_nodes(ast.parse(LAUNCH.read_text())))
    assert {ast.literal_eval(n["executable"]) for n in nodes} <= set(NODES)
