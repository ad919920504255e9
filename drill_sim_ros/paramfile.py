"""Read ROS 2 parameter files (``node: ros__parameters: ...``) the way rcl does.

rcl's YAML parser types plain scalars itself: ``7.96e10`` is a double to rcl but a string to
PyYAML's resolver, ``yes`` is a bool, ``1`` an int, and a quoted scalar is always a string.
Tools that read the same files outside a node (``drill-sim``) must agree with the node, so
this module composes the YAML tree with PyYAML and types the scalars with rcl's rules.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable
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
# rcl tries C's strtol(text, 0) (decimal, 0x hex, 0 octal), then strtod (decimal and hex
# floats, inf, infinity, nan), each only if it consumes the whole scalar without ERANGE.
_INT = re.compile(r"([+-]?)(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)")
_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")
_HEX = re.compile(r"[+-]?0[xX]([0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)([pP][+-]?[0-9]+)?")
_NAMED = re.compile(r"([+-]?)(inf|infinity|nan(\([0-9A-Za-z_]*\))?)", re.IGNORECASE)
_INT64 = (-(2**63), 2**63 - 1)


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
    number = _integer(text)
    if number is None:
        number = _double(text)
    return text if number is None else number


def _integer(text: str) -> int | None:
    """strtol(text, NULL, 0) over the whole text, or None (also on overflow)."""
    m = _INT.fullmatch(text)
    if m is None:
        return None
    digits = m[2]
    base = 16 if digits[:2] in ("0x", "0X") else 8 if digits.startswith("0") else 10
    value = int(digits[2:] if base == 16 else digits, base)
    value = -value if m[1] == "-" else value
    return value if _INT64[0] <= value <= _INT64[1] else None


def _double(text: str) -> float | None:
    """strtod(text) over the whole text, or None (also on overflow or underflow)."""
    named = _NAMED.fullmatch(text)
    if named:
        value = math.nan if named[2].lower().startswith("nan") else math.inf
        return -value if named[1] == "-" else value
    for pattern, parse in ((_DECIMAL, float), (_HEX, float.fromhex)):
        m = pattern.fullmatch(text)
        if m:
            value = parse(text)
            nonzero = any(c not in "0." for c in m[1])
            if math.isinf(value) or (nonzero and abs(value) < sys.float_info.min):
                return None  # ERANGE: rcl keeps the text as a string
            return value
    return None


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


Warn = Callable[[str], None]


def load_param_text(text: str | bytes, node_name: str = "/rig", source: str = "<text>",
                    on_warning: Warn | None = None) -> dict[str, Any]:
    """Parameters for ``node_name`` (fully qualified) from a parameter-file text (or its
    bytes: UTF-8, or UTF-16 with a byte-order mark, as libyaml reads them), flattened.

    Like rcl, a file with no parameters for the node (empty, only comments, or only other
    nodes' sections) gives no parameters; ``on_warning`` is told so."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        params = _parameters(root, node_name, source)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or getattr(exc, "reason", None)
        raise ParamFileError(f"{source}: not valid YAML{line}"
                             + (f" ({problem})" if problem else "")) from None
    except RecursionError:
        raise ParamFileError(f"{source}: nested too deeply to be a parameter file") from None
    if params is None:
        if on_warning is not None:
            on_warning(f"{source} holds no parameters for node '{node_name}'; using the "
                       f"defaults (as the rig does)")
        return {}
    return params


def _parameters(root: yaml.Node | None, node_name: str, source: str) -> dict[str, Any] | None:
    """The flattened parameters of ``node_name`` in the composed file, None if none."""
    if root is None:
        return None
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
    return params if found else None


def load_param_file(path: str | Path, node_name: str = "/rig",
                    on_warning: Warn | None = None) -> dict[str, Any]:
    """Read a parameter file for ``node_name``; raises ParamFileError with a one-line message."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ParamFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return load_param_text(data, node_name, source=str(path), on_warning=on_warning)
