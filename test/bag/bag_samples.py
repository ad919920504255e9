"""Sample bags and a reference CDR decoder shared by the bag tests (no rclpy)."""

from __future__ import annotations

import functools

from drill_sim_ros.bag import cdr, qos
from drill_sim_ros.bag.writer import BagWriter

FLOAT64 = "std_msgs/msg/Float64"
JOINT_STATE = "sensor_msgs/msg/JointState"
SCALARS = ("/bit_speed", "/top_drive_speed", "/string_torque")


@functools.cache
def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def deserialize(data: bytes, type_name: str = FLOAT64):
    """CDR bytes -> a message object, decoded by rosbags' Jazzy typestore."""
    return _typestore().deserialize_cdr(data, type_name)


def write_sample(path, n=100, *, compression="zstd", step_ns=10_000_000, **kw):
    """A bag with three Float64 topics and /joint_states, ``n`` rows at ``step_ns``."""
    profile = [qos.publisher_profile(10)]
    with BagWriter(path, compression=compression, **kw) as w:
        for t in SCALARS:
            w.add_topic(t, FLOAT64, profile)
        w.add_topic("/joint_states", JOINT_STATE, profile)
        for i in range(n):
            stamp = i * step_ns
            for k, t in enumerate(SCALARS):
                w.write(t, cdr.encode_float64(i + k / 10), stamp, stamp + 1)
            sec, nsec = cdr.split_ns(stamp)
            w.write(
                "/joint_states",
                cdr.encode_joint_state(sec, nsec, "", ["top_drive", "bit"], [i, -i], [1.0, 2.0]),
                stamp,
                stamp + 1,
            )
    return w
