"""Schema text and type hashes: the carried copy, its cross-check against the installed ROS 2
files (where they are installed), and the installed lookup for every other type."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from drill_sim_ros import catalogue
from drill_sim_ros.bag import UnknownMessageTypeError, msgdefs

ROOT = Path(__file__).resolve().parents[2]
CARRIED = msgdefs.CARRIED
WRITTEN = (catalogue.FLOAT64, catalogue.JOINT_STATE, catalogue.CLOCK)
NESTED = ("std_msgs/msg/Header", "builtin_interfaces/msg/Time")
SEP = "\n" + "=" * 80 + "\n"

needs_ros_files = pytest.mark.skipif(
    msgdefs.installed_file("std_msgs/msg/Float64") is None,
    reason="no ROS 2 message files installed (share/std_msgs/msg) to cross-check against")
needs_nav_msgs = pytest.mark.skipif(
    msgdefs.installed_file("nav_msgs/msg/Odometry") is None,
    reason="nav_msgs is not installed")


def _carried(type_name: str, suffix: str = ".msg") -> str:
    pkg, name = msgdefs.normalize_type(type_name)
    return (CARRIED / pkg / "msg" / f"{name}{suffix}").read_text(encoding="utf-8")


def _hash_in(doc: dict, type_name: str) -> str:
    return next(e["hash_string"] for e in doc["type_hashes"] if e["type_name"] == type_name)


# ------------------------------------------------------------------ the carried copy


def test_the_written_types_and_what_they_nest_are_carried():
    assert msgdefs.carried_types() == sorted(WRITTEN + NESTED)
    for type_name in msgdefs.carried_types():  # closed: every nested type is carried too
        for dep in msgdefs.dependencies(type_name):
            assert "{}/msg/{}".format(*msgdefs.normalize_type(dep)) in msgdefs.carried_types()
    sources = json.loads((CARRIED / "sources.json").read_text())
    assert sorted(sources) == sorted({t.split("/")[0] for t in msgdefs.carried_types()})


def test_joint_state_schema_text_is_exact():
    expected = (
        _carried("sensor_msgs/msg/JointState")
        + SEP + "MSG: std_msgs/Header\n" + _carried("std_msgs/msg/Header")
        + SEP + "MSG: builtin_interfaces/Time\n" + _carried("builtin_interfaces/msg/Time")
    )
    assert msgdefs.message_definition("sensor_msgs/msg/JointState") == expected


def test_float64_has_no_dependencies():
    text = msgdefs.message_definition("std_msgs/msg/Float64")
    assert text == _carried("std_msgs/msg/Float64")
    assert "=" * 80 not in text


def test_clock_nests_time():
    assert msgdefs.message_definition(catalogue.CLOCK) == (
        _carried(catalogue.CLOCK) + SEP + "MSG: builtin_interfaces/Time\n"
        + _carried("builtin_interfaces/msg/Time"))


@pytest.mark.parametrize("type_name", WRITTEN + NESTED)
def test_carried_hash_is_the_hash_of_the_carried_description(type_name):
    """RIHS01 recomputed from the carried type description, with nothing from ROS."""
    doc = json.loads(_carried(type_name, ".json"))
    want = _hash_in(doc, type_name)
    assert want.startswith("RIHS01_")
    assert msgdefs.type_hash(type_name) == want
    assert msgdefs.rihs01(doc["type_description_msg"]) == want


def test_rihs01_ignores_default_values_and_sees_field_changes():
    doc = json.loads(_carried("std_msgs/msg/Float64", ".json"))["type_description_msg"]
    want = msgdefs.rihs01(doc)
    doc["type_description"]["fields"][0]["default_value"] = "1.0"
    assert msgdefs.rihs01(doc) == want
    doc["type_description"]["fields"][0]["name"] = "value"
    assert msgdefs.rihs01(doc) != want


def test_carried_types_ignore_ament_prefix_path(monkeypatch, tmp_path):
    """A carried type's text and hash do not depend on what is installed where."""
    want = {t: (msgdefs.message_definition(t), msgdefs.type_hash(t)) for t in WRITTEN}
    fake = tmp_path / "share" / "std_msgs" / "msg"
    fake.mkdir(parents=True)
    (fake / "Float64.msg").write_text("float64 overridden\n")
    (fake / "Float64.json").write_text('{"type_hashes": []}')
    for prefixes in (str(tmp_path), str(tmp_path / "empty")):
        monkeypatch.setenv("AMENT_PREFIX_PATH", prefixes)
        assert {t: (msgdefs.message_definition(t), msgdefs.type_hash(t))
                for t in WRITTEN} == want


def test_short_form_type_names_accepted():
    assert msgdefs.message_definition("std_msgs/Float64") == msgdefs.message_definition(
        "std_msgs/msg/Float64"
    )


@pytest.mark.parametrize("name", ["foo_msgs/msg/Bar", "std_msgs/msg/NoSuchType", "garbage"])
def test_unknown_type_is_one_line_error(name):
    with pytest.raises(UnknownMessageTypeError) as exc:
        msgdefs.message_definition(name)
    assert "\n" not in str(exc.value)


# ------------------------------------------------------------------ the cross-check


@needs_ros_files
@pytest.mark.parametrize("type_name", WRITTEN + NESTED)
@pytest.mark.parametrize("suffix", [".msg", ".json"])
def test_carried_files_are_the_installed_files(type_name, suffix):
    installed = msgdefs.installed_file(type_name, suffix)
    assert installed is not None, f"{type_name}{suffix} is not installed"
    assert _carried(type_name, suffix) == installed.read_text(encoding="utf-8"), (
        f"the carried {type_name}{suffix} differs from {installed}: "
        f"run tools/carry_msgdefs.py")


@needs_ros_files
@pytest.mark.parametrize("type_name", WRITTEN + NESTED)
def test_carried_hash_is_the_installed_hash(type_name):
    doc = json.loads(msgdefs.installed_file(type_name, ".json").read_text())
    assert msgdefs.type_hash(type_name) == _hash_in(doc, type_name)


@needs_ros_files
def test_carry_tool_check_passes():
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "carry_msgdefs.py"), "--check"],
                         capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert run.returncode == 0, run.stderr


# ------------------------------------------------------------------ other types: installed


@needs_nav_msgs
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


@needs_nav_msgs
def test_installed_type_hash_matches_json():
    doc = json.loads(msgdefs.installed_file("nav_msgs/msg/Odometry", ".json").read_text())
    assert msgdefs.type_hash("nav_msgs/msg/Odometry") == _hash_in(doc, "nav_msgs/msg/Odometry")


@needs_nav_msgs
def test_unset_ament_prefix_path_falls_back_to_sys_prefix(monkeypatch):
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    assert "Pose" in msgdefs.message_definition("nav_msgs/msg/Odometry")


def test_prefixes_searched_in_order(monkeypatch, tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    for prefix, text in ((first, "float64 first\n"), (second, "float64 second\n")):
        (prefix / "share" / "demo_msgs" / "msg").mkdir(parents=True)
        (prefix / "share" / "demo_msgs" / "msg" / "Sample.msg").write_text(text)
    (second / "share" / "demo_msgs" / "msg" / "Other.msg").write_text("Sample sample\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{first}:{second}")
    assert msgdefs.message_definition("demo_msgs/msg/Sample") == "float64 first\n"
    # a type only in the second prefix is still found, and its dependency in the first
    assert msgdefs.message_definition("demo_msgs/msg/Other") == (
        "Sample sample\n" + SEP + "MSG: demo_msgs/Sample\nfloat64 first\n")
