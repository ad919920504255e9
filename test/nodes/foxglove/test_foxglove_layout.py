"""The shipped Foxglove layout: valid JSON in the SDK's documented layout format, up to date
with drill_sim_ros.layout, and every topic and message path it names is in the rig's
interface (the topics a running rig node publishes and subscribes, with their fields)."""

import inspect
import json
import re
import subprocess
import sys
from pathlib import Path

import foxglove.layouts as fl
import pytest

from drill_sim_ros import layout
from drill_sim_ros.nodes.foxglove import DEFAULT_PUBLISH_TOPICS
from drill_sim_ros.nodes.qos import import_message_type
from drill_sim_ros.nodes.rig import RigNode

from ..ros_graph import RosGraph

ROOT = Path(__file__).resolve().parents[3]
FILE = ROOT / "foxglove" / "drill_sim_ros.json"
CONTAINERS = {"split", "tab", "stack"}


def sdk_panel_types() -> set[str]:
    """The panelType of every panel class foxglove.layouts defines (built with defaults)."""
    kinds = set()
    for _, cls in inspect.getmembers(fl, inspect.isclass):
        if issubclass(cls, fl.BasePanel) and cls not in (fl.BasePanel, fl.Panel):
            kinds.add(cls()._to_dict()["panelType"])
    return kinds


def panels(node):
    """Every panel dict of a layout content tree (asserting the containers' shape)."""
    if node["type"] == "panel":
        yield node
        return
    assert node["type"] in CONTAINERS, node["type"]
    assert node["items"], "empty container"
    for item in node["items"]:
        assert item.get("proportion", 1) > 0
        yield from panels(item["content"])


def named_paths(panel):
    """(message path, role) pairs a panel reads or writes."""
    config, kind = panel["config"], panel["panelType"]
    if kind in ("Plot", "StateTransitions"):
        for series in config["paths"]:
            yield series["value"], "read"
            if "xValuePath" in series:
                yield series["xValuePath"], "read"
    elif kind == "DiagnosticsSummary":
        yield config["topicToRender"], "read"
    elif kind == "Publish":
        yield config["topicName"], "publish"
    else:
        raise AssertionError(f"the test does not know the paths of a {kind} panel")


@pytest.fixture(scope="module")
def rig_interface():
    """{topic: type} of what a rig node publishes and subscribes."""
    graph = RosGraph()
    try:
        rig = graph.add(RigNode(context=graph.context, use_global_arguments=False))
        name, ns = rig.get_name(), rig.get_namespace()
        pubs = dict((t, ts[0]) for t, ts in rig.get_publisher_names_and_types_by_node(name, ns))
        subs = dict((t, ts[0]) for t, ts in rig.get_subscriber_names_and_types_by_node(name, ns))
    finally:
        graph.close()
    return pubs, subs


def split_path(path: str) -> tuple[str, list[str]]:
    """'/joint_states.position[0]' -> ('/joint_states', ['position'])."""
    topic, _, rest = path.partition(".")
    return topic, [re.sub(r"\[.*?\]", "", f) for f in rest.split(".")] if rest else []


def field_exists(type_name: str, fields: list[str]) -> bool:
    msg_type = import_message_type(type_name)
    for f in fields:
        types = msg_type.get_fields_and_field_types()
        if f not in types:
            return False
        inner = re.sub(r"^sequence<(.*?)(,.*)?>$|\[.*\]$", r"\1", types[f]) or types[f]
        if "/" not in inner:
            return True  # a primitive (or an array of them): the path ends here
        msg_type = import_message_type(inner.replace("/", "/msg/", 1))
    return True


def test_layout_file_is_valid_json_and_up_to_date():
    data = json.loads(FILE.read_text(encoding="utf-8"))
    assert data["version"] == 1
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "foxglove_layout.py"), "--check"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert FILE.read_text(encoding="utf-8") == layout.text()


def test_layout_has_the_documented_shape_and_panel_types():
    data = json.loads(FILE.read_text(encoding="utf-8"))
    assert set(data) <= {"version", "variables", "userScripts", "content"}
    known = sdk_panel_types()
    found = [p["panelType"] for p in panels(data["content"])]
    assert set(found) <= known, set(found) - known
    assert {"Plot", "StateTransitions", "DiagnosticsSummary", "Publish"} <= set(found)
    for script in data["userScripts"].values():
        assert set(script) == {"name", "sourceCode"}


def test_every_topic_and_field_is_in_the_rig_interface(rig_interface):
    pubs, subs = rig_interface
    data = json.loads(FILE.read_text(encoding="utf-8"))
    script = data["userScripts"]["phase_plane"]["sourceCode"]
    script_inputs = json.loads(re.search(r"inputs = (\[.*?\]);", script)[1])
    assert re.search(rf'output = "{layout.PHASE_PLANE_TOPIC}"', script)
    assert all(t in pubs for t in script_inputs)
    checked = set()
    for panel in panels(data["content"]):
        for path, role in named_paths(panel):
            topic, fields = split_path(path)
            if topic in layout.PLANNED_TOPICS:
                assert topic not in pubs, f"{topic} exists now: move it out of PLANNED_TOPICS"
                continue
            if topic == layout.PHASE_PLANE_TOPIC:
                assert all(re.search(rf"\b{f}:", script) for f in fields), path
                continue
            if role == "publish":
                assert topic in subs and topic.lstrip("/") in DEFAULT_PUBLISH_TOPICS, topic
                assert panel["config"]["datatype"] == subs[topic]
                continue
            type_name = pubs.get(topic) or subs.get(topic)
            assert type_name is not None, f"{path}: {topic} is not in the rig's interface"
            assert field_exists(type_name, fields), f"{path}: no such field in {type_name}"
            checked.add(topic)
    assert {"/bit_speed", "/top_drive_speed", "/cmd_speed", "/string_torque",
            "/friction_torque", "/diagnostics", "/cmd_wob"} <= checked
