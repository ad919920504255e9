"""``drill-sim`` reads a parameter file as the rig does: every plain scalar gets the type and
value that rcl's own parser gives it (rcl is the reference: a node started with the file)."""

import math

import rclpy
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.context import Context
from rclpy.node import Node

from drill_sim_ros.paramfile import load_param_text

LITERALS = ["010", "0x10", "-010", "+5", "08", "00", "-0", "1_000", "0o10", "0b11", "0xg", "0x",
            "0X1A", "-0x10", "0x1p3", "0x.8p1", "1.", ".5", "+.5", "07.5", "1e3", "1E3", "1e",
            "0e5", "1e400", "1e-400", "inf", "-inf", ".inf", "-.inf", "INFINITY", "nan",
            "99999999999999999999", "9223372036854775807", "9223372036854775808",
            "-9223372036854775808", "0xFFFFFFFFFFFFFFFFFF", "1.5e3x", "yes", "Off", "abc"]


def rcl_reads(tmp_path, scalars):
    """What rcl makes of each scalar: a node started with a file holding them."""
    path = tmp_path / "p.yaml"
    text = "rig:\n  ros__parameters:\n" + "".join(
        f"    k{i}: {s}\n" for i, s in enumerate(scalars))
    path.write_text(text)
    context = Context()
    rclpy.init(args=["--ros-args", "--params-file", str(path)], context=context)
    try:
        node = Node("rig", context=context, automatically_declare_parameters_from_overrides=True)
        values = [node.get_parameter(f"k{i}").value for i in range(len(scalars))]
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    return text, values


def same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return type(a) is type(b) and a == b


def check(tmp_path, scalars):
    text, expected = rcl_reads(tmp_path, scalars)
    ours = load_param_text(text)
    got = [ours[f"k{i}"] for i in range(len(scalars))]
    wrong = [(s, g, e) for s, g, e in zip(scalars, got, expected, strict=True) if not same(g, e)]
    assert not wrong, wrong


def test_literals_typed_as_rcl_types_them(tmp_path):
    check(tmp_path, LITERALS)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.text(alphabet="0123456789+-.xXeEpPabcfinINF_", min_size=1, max_size=8)
                .filter(lambda s: s[0] not in "-." and not s.startswith(("+-", "+.-"))),
                min_size=20, max_size=40))
def test_random_numeric_scalars_typed_as_rcl_types_them(tmp_path_factory, scalars):
    check(tmp_path_factory.mktemp("rcl"), scalars)
