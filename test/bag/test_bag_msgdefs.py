"""Schema text and type hashes from the installed share/<pkg>/msg files."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from drill_sim_ros.bag import UnknownMessageTypeError, msgdefs

SHARE = Path(sys.prefix) / "share"


def _msg(pkg: str, name: str) -> str:
    return (SHARE / pkg / "msg" / f"{name}.msg").read_text()


def test_joint_state_schema_text_is_exact():
    sep = "\n" + "=" * 80 + "\n"
    expected = (
        _msg("sensor_msgs", "JointState")
        + sep
        + "MSG: std_msgs/Header\n"
        + _msg("std_msgs", "Header")
        + sep
        + "MSG: builtin_interfaces/Time\n"
        + _msg("builtin_interfaces", "Time")
    )
    assert msgdefs.message_definition("sensor_msgs/msg/JointState") == expected


def test_float64_has_no_dependencies():
    text = msgdefs.message_definition("std_msgs/msg/Float64")
    assert text == _msg("std_msgs", "Float64")
    assert "=" * 80 not in text


def test_dependencies_sorted_each_once():
    # nav_msgs/Odometry: Header, PoseWithCovariance, TwistWithCovariance, nested Pose/Twist...
    text = msgdefs.message_definition("nav_msgs/msg/Odometry")
    headers = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert len(headers) == len(set(headers))
    assert headers[0] == "MSG: geometry_msgs/PoseWithCovariance"
    assert "MSG: std_msgs/Header" in headers
    assert "MSG: builtin_interfaces/Time" in headers
    assert msgdefs.dependencies("nav_msgs/msg/Odometry") == [
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/TwistWithCovariance",
        "std_msgs/Header",
    ]


def test_type_hash_matches_json():
    doc = json.loads((SHARE / "sensor_msgs" / "msg" / "JointState.json").read_text())
    want = next(
        e["hash_string"]
        for e in doc["type_hashes"]
        if e["type_name"] == "sensor_msgs/msg/JointState"
    )
    assert msgdefs.type_hash("sensor_msgs/msg/JointState") == want
    assert want.startswith("RIHS01_")
    assert msgdefs.type_hash("rosgraph_msgs/msg/Clock").startswith("RIHS01_")


def test_short_form_type_names_accepted():
    assert msgdefs.message_definition("std_msgs/Float64") == msgdefs.message_definition(
        "std_msgs/msg/Float64"
    )


@pytest.mark.parametrize("name", ["foo_msgs/msg/Bar", "std_msgs/msg/NoSuchType", "garbage"])
def test_unknown_type_is_one_line_error(name):
    with pytest.raises(UnknownMessageTypeError) as exc:
        msgdefs.message_definition(name)
    assert "\n" not in str(exc.value)


def test_unset_ament_prefix_path_falls_back_to_sys_prefix(monkeypatch):
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    assert "float64 data" in msgdefs.message_definition("std_msgs/msg/Float64")


def test_prefixes_searched_in_order(monkeypatch, tmp_path):
    fake = tmp_path / "share" / "std_msgs" / "msg"
    fake.mkdir(parents=True)
    (fake / "Float64.msg").write_text("float64 overridden\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{tmp_path}:{sys.prefix}")
    assert msgdefs.message_definition("std_msgs/msg/Float64") == "float64 overridden\n"
    # a type only in the second prefix is still found
    assert msgdefs.message_definition("std_msgs/msg/Header").startswith("#")
