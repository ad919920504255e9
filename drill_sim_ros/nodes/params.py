"""ROS parameter glue shared by the nodes: descriptors from the parameter tables.

:func:`descriptor` turns a :class:`drill_sim_ros.paramspec.ParamSpec` (the rig's and the
controller's tables) into the ``ParameterDescriptor`` that ``ros2 param describe`` shows:
type, description with unit, range, choices, read-only. :func:`read_only_descriptor` serves
the recorder's and replay's start-up parameters.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)

from ..paramspec import ParamSpec

__all__ = ["NodeParameterError", "descriptor", "plain", "read_only_descriptor"]

ROS_TYPES = {
    "double": ParameterType.PARAMETER_DOUBLE,
    "integer": ParameterType.PARAMETER_INTEGER,
    "bool": ParameterType.PARAMETER_BOOL,
    "string": ParameterType.PARAMETER_STRING,
    "double_array": ParameterType.PARAMETER_DOUBLE_ARRAY,
}


class NodeParameterError(ValueError):
    """A start-up parameter has a wrong type or value (one-line message naming it)."""


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """The ParameterDescriptor of ``spec``: its ROS type, ``description [unit]`` with a note
    for read-only and structural parameters, a range when both bounds are finite (else
    ``>= low`` in the constraints text), and the allowed choices."""
    text = spec.description
    if spec.unit:
        text += f" [{spec.unit}]"
    if spec.read_only:
        text += " (read-only)"
    elif spec.structural:
        text += " (structural: a new value is applied on ~/reset)"
    desc = ParameterDescriptor(name=spec.name, type=ROS_TYPES[spec.kind], description=text,
                               read_only=spec.read_only)
    if spec.choices:
        desc.additional_constraints = "one of: " + ", ".join(spec.choices)
    finite = (spec.low is not None and spec.high is not None
              and math.isfinite(spec.low) and math.isfinite(spec.high))
    if finite and spec.kind == "double":
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    elif finite and spec.kind == "integer":
        desc.integer_range = [IntegerRange(
            from_value=int(spec.low), to_value=int(spec.high), step=1)]
    elif spec.low is not None and math.isfinite(spec.low):
        desc.additional_constraints = f">= {spec.low:g}"
    return desc


def read_only_descriptor(kind: int, text: str, *, dynamic: bool = False) -> ParameterDescriptor:
    """A read-only parameter of ROS type ``kind`` (any type when ``dynamic``)."""
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_NOT_SET if dynamic else kind,
        description=text,
        read_only=True,
        dynamic_typing=dynamic,
    )


def plain(value: Any) -> Any:
    """A parameter value as plain Python (arrays as lists)."""
    if isinstance(value, (str, bytes, bool, int, float)) or value is None:
        return value
    if isinstance(value, Sequence) or hasattr(value, "tolist"):
        return list(value)
    return value
