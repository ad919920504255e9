"""The rig's output topics and how each is filled from a row of the physics outputs.

Shared by the rig node (live), ``drill-sim simulate`` (offline bags) and the bag tools, so
that a live bag and an offline bag carry the same topics with the same meaning.
"""

from __future__ import annotations

FLOAT64 = "std_msgs/msg/Float64"
JOINT_STATE = "sensor_msgs/msg/JointState"
CLOCK = "rosgraph_msgs/msg/Clock"

#: Float64 topics (relative names) and the output field each carries, SI units.
SCALAR_TOPICS: dict[str, str] = {
    "bit_speed": "bit_speed",  # rad/s
    "top_drive_speed": "top_drive_speed",  # rad/s
    "string_torque": "string_torque",  # N·m, m of eq. (8), at the surface
    "friction_torque": "friction_torque",  # N·m, m_f, eqs (4)-(5)
    "bit_torque": "bit_torque",  # N·m, Δm = m - m_f, eq. (8)
    "motor_torque": "motor_torque",  # N·m
}
JOINT_NAMES = ("top_drive", "bit")
#: JointState arrays per joint: position (rad), velocity (rad/s), effort (N·m).
JOINT_POSITION = ("top_drive_angle", "bit_angle")
JOINT_VELOCITY = ("top_drive_speed", "bit_speed")
JOINT_EFFORT = ("motor_torque", "bit_torque")
