"""Parameter specifications: one table format for the rig and the controller (no ROS).

A :class:`ParamSpec` names one parameter with its type, unit, default and range. The rig's
table is :data:`drill_sim_ros.rig_parameters.RIG_PARAMETERS` (the model's
:data:`drill_sim_ros.physics.config.PARAMETERS` and the node's run-time ones), the
controller's :data:`drill_sim_ros.control.controller.CONTROLLER_PARAMETERS`.
:meth:`ParamSpec.check` is the one validation path for a single value, :func:`validate` for
a set of named values; the nodes build their ``ParameterDescriptor`` from the same spec
(:func:`drill_sim_ros.nodes.params.descriptor`), and :func:`markdown_table` writes the
parameter tables of the docs.

>>> spec = ParamSpec("drive.kp", "double", 38000.0, "N*m*s/rad", "PI gain", 0.0, INF)
>>> spec.check(40000)
40000.0
>>> spec.check(-1.0)
Traceback (most recent call last):
...
drill_sim_ros.paramspec.ConfigError: drive.kp: must be >= 0, got -1
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["EXECUTOR", "INF", "KINDS", "ConfigError", "ParamSpec", "markdown_table", "one_line",
           "validate"]

INF = math.inf
#: The value types a parameter can have (the ROS parameter types the nodes declare).
KINDS = ("double", "integer", "bool", "string", "double_array")


class ConfigError(ValueError):
    """A bad parameter; ``str()`` is one line naming it, ``.name`` is the parameter."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.name = name


def one_line(exc: BaseException) -> str:
    """An exception's message on one line (its type name if it has none)."""
    return " ".join(str(exc).split()) or type(exc).__name__


@dataclass(frozen=True)
class ParamSpec:
    """One parameter. ``low``/``high`` are inclusive bounds (numbers); ``choices`` the
    allowed strings; ``structural`` ones wait for the rig's ``~/reset``; ``read_only`` ones
    are fixed for a node's lifetime; ``scope`` says who acts on the value: ``physics`` the
    model's dynamics, ``node`` a node alone (the model at most checks it), ``controller``
    the controller."""

    name: str
    kind: str
    default: Any
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    structural: bool = False
    read_only: bool = False
    scope: str = "physics"

    def check(self, value: Any) -> Any:
        """``value`` in its canonical type (ints become floats for doubles) or ConfigError
        naming the parameter: wrong type, not finite, out of range or not a choice."""
        name = self.name
        if self.kind == "double":
            value = _number(name, value, self.unit)
        elif self.kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(name, f"expected an integer, got {type(value).__name__} "
                                        f"{value!r}")
        elif self.kind == "bool":
            if not isinstance(value, bool):
                raise ConfigError(name, f"expected true or false, got {value!r}")
            return value
        elif self.kind == "string":
            if not isinstance(value, str):
                raise ConfigError(name, f"expected a string, got {value!r}")
            if self.choices and value not in self.choices:
                raise ConfigError(name, f"must be one of {', '.join(self.choices)}, "
                                        f"got {value!r}")
            return value
        else:
            if not isinstance(value, (list, tuple)) or not value:
                raise ConfigError(name, f"expected a non-empty list of numbers, got {value!r}")
            return [_number(name, item, self.unit, "values") for item in value]
        if self.low is not None and value < self.low:
            raise ConfigError(name, f"must be >= {self.low:g}, got {value:g}")
        if self.high is not None and value > self.high:
            raise ConfigError(name, f"must be <= {self.high:g}, got {value:g}")
        return value

    def range_text(self) -> str:
        """The accepted values in words, for tables: ``0.1-4``, ``>= 0``, ``a, b``."""
        if self.choices:
            return ", ".join(self.choices)
        lo = self.low if self.low is not None and math.isfinite(self.low) else None
        hi = self.high if self.high is not None and math.isfinite(self.high) else None
        if lo is not None and hi is not None:
            return f"{lo:g} to {hi:g}"
        if lo is not None:
            return f">= {lo:g}"
        if hi is not None:
            return f"<= {hi:g}"
        return ""


#: The nodes' ``executor`` parameter (rig, controller, recorder, replay, foxglove).
EXECUTOR = ParamSpec("executor", "string", "events", "",
                     "rclpy executor that spins the node: single_threaded or events (rclpy's "
                     "experimental EventsExecutor)", choices=("single_threaded", "events"),
                     read_only=True, scope="node")


def _number(name: str, value: Any, unit: str, what: str = "") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        got = f"{type(value).__name__} {value!r}"
        raise ConfigError(name, f"expected a list of numbers, got {value!r}" if what else
                                f"expected a number ({unit or 'no unit'}), got {got}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(name, f"{what or 'value'} must be finite, got {value}"
                          if what else f"must be finite, got {value}")
    return value


def validate(specs: Mapping[str, ParamSpec], values: Mapping[str, Any]) -> dict[str, Any]:
    """Check named values against ``specs`` (unknown names are errors); coerced copies."""
    out = {}
    for name, value in values.items():
        spec = specs.get(name)
        if spec is None:
            raise ConfigError(name, "unknown parameter")
        out[name] = spec.check(value)
    return out


_UNIT_TEXT = (("kg*m^2", "kg·m²"), ("kg/m^3", "kg/m³"), ("rad/s^2", "rad/s²"), ("*", "·"))
_KIND_TEXT = {"double_array": "double[]"}


def _cell(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        return "[" + ", ".join(_cell(v) for v in value) + "]"
    if isinstance(value, str):
        return f"`{value}`" if value else '`""`'
    return str(value)


def markdown_table(specs: Iterable[ParamSpec]) -> str:
    """A Markdown table of ``specs``: name (S = structural, R = read-only), type, unit,
    default, accepted range and meaning. The docs' parameter tables are this text."""
    rows = ["| name | type | unit | default | range | meaning |", "|---|---|---|---|---|---|"]
    for s in specs:
        unit = s.unit
        for plain, pretty in _UNIT_TEXT:
            unit = unit.replace(plain, pretty)
        flag = " (R)" if s.read_only else " (S)" if s.structural else ""
        meaning = s.description.replace("|", "\\|")
        rows.append(f"| `{s.name}`{flag} | {_KIND_TEXT.get(s.kind, s.kind)} | {unit} | "
                    f"{_cell(s.default)} | {s.range_text()} | {meaning} |")
    return "\n".join(rows) + "\n"
