"""The demo's files: the shipped inputs it reads and the bags it records, read back.

:func:`data_path` finds a shipped file (a parameter file, the Foxglove layout) in the source
tree, else in the installed share directory; :func:`rows_from_bag` turns a recorded run
back into the model's output rows.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .. import catalogue
from ..physics import AXIAL_COLUMN, COLUMN

__all__ = ["data_path", "layout_path", "rows_from_bag"]

NS = 1_000_000_000
#: Drilling Float64 topics the demo's bag reader puts on sim time (the rest is in joint_states).
DRILLING_SCALARS = ("rop", "hole_depth", "depth_of_cut")


def data_path(*parts: str) -> Path:
    """A data file from the source tree, else from the installed share directory."""
    here = Path(__file__).resolve().parents[2].joinpath(*parts)
    if here.exists():
        return here
    return Path(sys.prefix, "share", "drill_sim_ros", *parts)


def layout_path() -> Path:
    """The shipped Foxglove layout, foxglove/drill_sim_ros.json."""
    return data_path("foxglove", "drill_sim_ros.json")


def rows_from_bag(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The recorded run as output rows (OUTPUT_FIELDS columns, and AXIAL_FIELDS when the
    rig had axial dynamics; sim time) and the speed commands as (sim time, rad/s) rows.
    Sim time is each joint_states header stamp; Float64
    messages are put on sim time through their receive (log) times."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    from ..bag.reader import BagReader

    joints: list[tuple[int, int, list, list, list]] = []
    scalars: dict[str, list[tuple[int, float]]] = {
        topic: [] for topic in ("/string_torque", "/friction_torque", "/cmd_speed",
                                *("/" + t for t in DRILLING_SCALARS))}
    for topic, _type, data, log_ns, _pub in BagReader(path).messages():
        if topic == "/joint_states":
            js = deserialize_message(data, JointState)
            stamp_ns = js.header.stamp.sec * NS + js.header.stamp.nanosec
            joints.append((log_ns, stamp_ns, js.position, js.velocity, js.effort))
        elif topic in scalars:
            scalars[topic].append((log_ns, deserialize_message(data, Float64).data))
    if not joints:
        raise RuntimeError(f"{path}: no joint_states recorded")
    # Keep the run after the last restart (the demo resets the rig once it is recorded).
    start = 0
    for i in range(1, len(joints)):
        if joints[i][1] < joints[i - 1][1]:
            start = i
    first_log = joints[start][0]
    joints = sorted(joints[start:], key=lambda j: j[1])
    scalars = {k: [s for s in v if s[0] >= first_log] for k, v in scalars.items()}
    log = np.array([j[0] for j in joints], dtype=float)
    stamp = np.array([j[1] for j in joints], dtype=float) / NS
    order = np.argsort(log, kind="stable")
    axial = len(joints[0][2]) == 4  # the block and bit_axial joints too
    _, position, velocity, effort = catalogue.joints(axial)
    col = AXIAL_COLUMN
    rows = np.zeros((len(joints), len(AXIAL_COLUMN) if axial else len(COLUMN)))
    rows[:, col["time"]] = stamp
    for fields, part in ((position, 2), (velocity, 3), (effort, 4)):
        for i, field in enumerate(fields):
            rows[:, col[field]] = [j[part][i] for j in joints]
    rows[:, col["stuck"]] = rows[:, col["bit_speed"]] == 0.0  # exactly 0 while stuck

    def on_sim_time(samples: list[tuple[int, float]]) -> tuple[np.ndarray, np.ndarray]:
        if not samples:
            return np.zeros(0), np.zeros(0)
        s = np.array(samples)
        return np.interp(s[:, 0], log[order], stamp[order]), s[:, 1]

    filled = ["string_torque", "friction_torque", *(DRILLING_SCALARS if axial else ())]
    for topic, column in (("/" + name, name) for name in filled):
        t, v = on_sim_time(scalars[topic])
        if len(t):
            idx = np.clip(np.searchsorted(t, stamp, side="right") - 1, 0, len(t) - 1)
            rows[:, col[column]] = v[idx]
    t, v = on_sim_time(scalars["/cmd_speed"])
    return rows, np.column_stack([t, v]) if len(t) else np.zeros((0, 2))
