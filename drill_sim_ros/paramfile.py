"""Read ROS 2 parameter files (``node: ros__parameters: ...``) the way rcl does.

rcl's YAML parser types plain scalars itself: ``7.96e10`` is a double to rcl but a string to
PyYAML's resolver, ``yes`` is a bool, ``1`` an int, and a quoted scalar is always a string.
Tools that read the same files outside a node (``drill-sim``) must agree with the node, so
this module composes the YAML tree with PyYAML and types the scalars with rcl's rules.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml

_TRUE = {"y", "Y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON"}
_FALSE = {"n", "N", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF"}
_SPECIAL_FLOATS = {
    ".nan": math.nan, ".NaN": math.nan, ".NAN": math.nan,
    ".inf": math.inf, ".Inf": math.inf, ".INF": math.inf,
    "+.inf": math.inf, "+.Inf": math.inf, "+.INF": math.inf,
    "-.inf": -math.inf, "-.Inf": -math.inf, "-.INF": -math.inf,
}
_INT = re.compile(r"[+-]?[0-9]+")
_FLOAT = re.compile(
    r"[+-]?(([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|inf|infinity|nan)", re.IGNORECASE
)


class ParamFileError(ValueError):
    """A parameter file that cannot be read; the message is one line for the user."""


def typed_scalar(text: str, plain: bool = True) -> Any:
    """Type one YAML scalar as rcl does: bool, then int, then double, else string."""
    if not plain:
        return text
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if text in _SPECIAL_FLOATS:
        return _SPECIAL_FLOATS[text]
    if _INT.fullmatch(text):
        return int(text, 10)
    if _FLOAT.fullmatch(text):
        return float(text)
    return text


def _value(node: yaml.Node, where: str) -> Any:
    if isinstance(node, yaml.ScalarNode):
        return typed_scalar(node.value, plain=node.style is None)
    if isinstance(node, yaml.SequenceNode):
        items = []
        for item in node.value:
            if not isinstance(item, yaml.ScalarNode):
                raise ParamFileError(f"{where}: nested lists are not ROS parameters")
            items.append(typed_scalar(item.value, plain=item.style is None))
        kinds = sorted({type(item).__name__ for item in items})
        if len(kinds) > 1:  # rcl refuses such a file too
            raise ParamFileError(f"{where}: a list must hold one type, got {' and '.join(kinds)}"
                                 f" (write 2900.0, not 2900, in a list of doubles)")
        return items
    raise ParamFileError(f"{where}: unexpected mapping")


def _flatten(node: yaml.Node, prefix: str, out: dict[str, Any]) -> None:
    if not isinstance(node, yaml.MappingNode):
        raise ParamFileError(f"'{prefix or 'ros__parameters'}' must be a mapping")
    for key_node, value_node in node.value:
        key = str(key_node.value)
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value_node, yaml.MappingNode):
            _flatten(value_node, name, out)
        else:
            out[name] = _value(value_node, name)


def _matches(pattern: str, fq_name: str) -> bool:
    """rcl's node-name matching: ``/**`` and ``*`` wildcards, leading slash optional."""
    pattern = pattern if pattern.startswith("/") else "/" + pattern
    regex = "".join(
        ".*" if part == "**" else "[^/]*" if part == "*" else re.escape(part)
        for part in re.split(r"(\*\*|\*)", pattern)
    )
    return re.fullmatch(regex, fq_name) is not None


def load_param_text(text: str, node_name: str = "/rig", source: str = "<text>") -> dict[str, Any]:
    """Parameters for ``node_name`` (fully qualified) from a parameter-file text, flattened."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise ParamFileError(f"{source}: not valid YAML{line}") from None
    if root is None:
        raise ParamFileError(f"{source}: the file is empty")
    if not isinstance(root, yaml.MappingNode):
        raise ParamFileError(f"{source}: expected 'NODE: ros__parameters: ...' at the top")
    params: dict[str, Any] = {}
    found = False
    # Wildcard entries first, so that an entry naming the node exactly wins.
    entries = sorted(root.value, key=lambda kv: "*" not in str(kv[0].value))
    for key_node, value_node in entries:
        if not _matches(str(key_node.value), node_name):
            continue
        if not isinstance(value_node, yaml.MappingNode):
            raise ParamFileError(f"{source}: '{key_node.value}' must hold 'ros__parameters'")
        for sub_key, sub_value in value_node.value:
            if sub_key.value != "ros__parameters":
                raise ParamFileError(
                    f"{source}: '{key_node.value}.{sub_key.value}': expected 'ros__parameters'"
                )
            _flatten(sub_value, "", params)
            found = True
    if not found:
        raise ParamFileError(f"{source}: no 'ros__parameters' section for node '{node_name}'")
    return params


def load_param_file(path: str | Path, node_name: str = "/rig") -> dict[str, Any]:
    """Read a parameter file for ``node_name``; raises ParamFileError with a one-line message."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParamFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return load_param_text(text, node_name, source=str(path))
