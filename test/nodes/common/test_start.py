"""The nodes' console entry points (``drill_sim_ros.nodes.start``) without ROS 2."""

import importlib
import signal

import pytest

from drill_sim_ros.nodes import start


@pytest.fixture(autouse=True)
def _keep_pytest_s_signal_handlers(monkeypatch):
    monkeypatch.setattr(signal, "signal", lambda signum, handler: None)


def test_without_ros_an_entry_point_says_so_in_one_line_and_exits_2(monkeypatch, capsys):
    def missing(name):
        raise ModuleNotFoundError("No module named 'builtin_interfaces'",
                                  name="builtin_interfaces")

    monkeypatch.setattr(importlib, "import_module", missing)
    assert start.rig() == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("rig: ROS 2 is not installed here")
    assert "builtin_interfaces" in err and "drill_sim_ros[ros]" in err


def test_a_missing_module_of_the_package_itself_is_not_reported_as_missing_ros(monkeypatch):
    def missing(name):
        raise ModuleNotFoundError(f"No module named '{name}'", name=name)

    monkeypatch.setattr(importlib, "import_module", missing)
    with pytest.raises(ModuleNotFoundError):
        start.controller()
