"""Parameter files are typed as rcl types them."""

import math

import pytest

from drill_sim_ros.paramfile import ParamFileError, load_param_file, load_param_text, typed_scalar


@pytest.mark.parametrize(
    ("text", "value"),
    [("7.96e10", 7.96e10), ("1", 1), ("-3", -3), ("2.5", 2.5), (".5", 0.5), ("true", True),
     ("False", False), ("yes", True), ("abc", "abc"), ("1e3", 1000.0), ("-.inf", -math.inf)],
)
def test_plain_scalars_follow_rcl(text, value):
    assert typed_scalar(text) == value
    assert type(typed_scalar(text)) is type(value)


def test_quoted_scalars_stay_strings():
    params = load_param_text('rig:\n  ros__parameters:\n    a: "7.96e10"\n    b: 7.96e10\n')
    assert params == {"a": "7.96e10", "b": 7.96e10}


def test_nesting_flattens_and_exact_names_override_wildcards():
    text = """
/**:
  ros__parameters:
    rate_hz: 500.0
    friction: {wob: 1.0}
rig:
  ros__parameters:
    friction:
      wob: 2.0
      list: [1.0, 2.5]
other:
  ros__parameters:
    rate_hz: 1.0
"""
    assert load_param_text(text) == {"rate_hz": 500.0, "friction.wob": 2.0,
                                     "friction.list": [1.0, 2.5]}
    assert load_param_text(text, "/other")["rate_hz"] == 1.0
    assert load_param_text(text, "/ns/rig")["rate_hz"] == 500.0


@pytest.mark.parametrize(
    ("text", "message"),
    [("rig: [1, 2]\n", "must hold 'ros__parameters'"),
     ("rig:\n  params:\n    a: 1\n", "expected 'ros__parameters'"),
     ("rig:\n  ros__parameters:\n    a: [[1]]\n", "nested lists"),
     ("rig:\n  ros__parameters:\n    x: " + "{a: " * 3000 + "1" + "}" * 3000, "too deeply"),
     ("\x00\x01binary", "not valid YAML"),
     ("rig:\n  ros__parameters:\n    a: [2900, 388.0]\n", "one type, got float and int"),
     ("rig: {ros__parameters: {a: 1}\n", "not valid YAML")],
)
def test_bad_files_give_one_line_errors(text, message):
    with pytest.raises(ParamFileError, match=message) as err:
        load_param_text(text)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("text", ["", "# only a comment\n", "foo:\n  ros__parameters:\n    a: 1\n"])
def test_files_without_parameters_for_the_node_give_the_defaults_and_a_warning(text):
    warnings = []
    assert load_param_text(text, on_warning=warnings.append) == {}
    assert len(warnings) == 1 and "no parameters for node '/rig'" in warnings[0]


def test_utf16_files_read_like_libyaml(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_bytes("rig:\n  ros__parameters:\n    rate_hz: 500.0\n".encode("utf-16"))
    assert load_param_file(path) == {"rate_hz": 500.0}


def test_missing_file(tmp_path):
    with pytest.raises(ParamFileError, match="cannot read"):
        load_param_file(tmp_path / "nope.yaml")
