"""Without ``simulation_interfaces`` (a pip venv where ``make venv`` could not build it) the
rig starts as usual, with one warning, and serves everything but the standard services."""

import sys

import pytest
import rclpy

from drill_sim_ros.nodes import simulation_services
from drill_sim_ros.nodes.rig import RigNode

from ..ros_graph import RosGraph


class _Logger:
    def __init__(self):
        self.lines = []

    def warning(self, text):
        self.lines.append(text)


class _Node:
    def __init__(self):
        self.logger = _Logger()

    def get_logger(self):
        return self.logger


@pytest.fixture
def without_interfaces(monkeypatch):
    for name in [m for m in sys.modules if m.split(".")[0] == "simulation_interfaces"]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "simulation_interfaces", None)  # import fails


def test_attach_warns_once_and_serves_nothing(without_interfaces):
    node = _Node()
    assert simulation_services.attach(node, rig=None) is None
    assert len(node.logger.lines) == 1
    line = node.logger.lines[0]
    assert "\n" not in line
    assert line.startswith("simulation_interfaces is not installed")
    assert "make venv" in line


class Graph(RosGraph):
    def __init__(self):
        super().__init__("probe")
        self.rig = self.add(RigNode(context=self.context, use_global_arguments=False))


def test_the_rig_runs_without_the_standard_services(without_interfaces, node_factory):
    g = node_factory(Graph)
    assert g.rig._simulation is None
    assert g.spin_until(lambda: "/rig/pause" in {
        n for n, _ in g.node.get_service_names_and_types()})
    names = {name for name, _ in g.node.get_service_names_and_types()}
    assert "/rig/reset" in names
    assert not any(n.endswith(("_simulation", "_simulation_state", "_simulator_features"))
                   for n in names)
    assert rclpy.ok(context=g.context)
