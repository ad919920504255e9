"""The rig's interface in one place: every topic and every measured channel (no ROS).

Everything that names a topic or a channel is built from these tables: the rig node and
``drill-sim simulate`` (the output topics and joints, the bag's topic list), the command
topics and their diagnostics, the surface sensors and their parameters
(:mod:`drill_sim_ros.physics.sensors`), the telemetry frame
(:mod:`drill_sim_ros.physics.telemetry`), the downhole memory, the WITS feed, the
controller's ``measurements: surface`` topics, the Foxglove layout and the topic table of
docs/nodes.md (``tools/topic_table.py``). Adding a surface channel is one row of
:data:`SURFACE_CHANNELS` plus the physics that fills its output field.

A rate given in Hz must divide the physics ``rate_hz`` into whole steps
(:func:`whole_steps`); :data:`METRIC_RATE` is the rate of the rows that metrics and rewards
are computed from.

This module imports only :mod:`drill_sim_ros.paramspec` (for ConfigError), so that every
layer, the physics core and the WITS feed included, may import it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .paramspec import ConfigError

__all__ = ["AXIAL_TOPICS", "CLOCK", "CLOCK_QOS", "COMMANDS", "COMMAND_QOS", "COMMAND_TOPICS",
           "DIAGNOSTIC_ARRAY", "FLOAT64", "FRAME_VALUES", "HYDRAULIC_TOPICS", "JOINTS",
           "JOINT_NAMES", "JOINT_STATE", "MEMORY_CHANNELS", "METRIC_RATE", "MOTOR_TOPICS",
           "OUTPUT_QOS", "SCALAR_TOPICS", "SURFACE_CHANNELS", "TOPICS", "Channel",
           "FrameValue", "MemoryChannel", "QoS", "Topic", "instrument_topic_specs", "joints",
           "scalar_topics", "whole_steps"]

FLOAT64 = "std_msgs/msg/Float64"
JOINT_STATE = "sensor_msgs/msg/JointState"
CLOCK = "rosgraph_msgs/msg/Clock"
DIAGNOSTIC_ARRAY = "diagnostic_msgs/msg/DiagnosticArray"

#: Hz: rows per second that the metrics, the rewards and ``drill-sim simulate``'s default
#: record rate use.
METRIC_RATE = 100.0


def whole_steps(name: str, rate: float, physics_rate: float) -> int:
    """Physics steps per period of ``rate`` (Hz), which must divide ``physics_rate`` (Hz)
    into whole steps: ConfigError naming ``name`` otherwise."""
    steps = round(physics_rate / rate) if rate > 0.0 else 0
    if steps < 1 or abs(steps * rate - physics_rate) > 1e-9 * physics_rate:
        raise ConfigError(name, f"must divide rate_hz = {physics_rate:g} Hz into whole steps, "
                                f"got {rate:g}")
    return steps


@dataclass(frozen=True)
class QoS:
    """A topic's quality of service: reliable, volatile, keep the last ``depth``."""

    depth: int = 10
    lockstep_depth: int = 0  # the depth in lockstep, 0: the same

    def text(self) -> str:
        """How the docs state it."""
        more = f" ({self.lockstep_depth} in lockstep)" if self.lockstep_depth else ""
        return f"reliable, volatile, keep last {self.depth}{more}"


OUTPUT_QOS = QoS()
#: Commands: in lockstep each one is one period, and none may fall out of the queue.
COMMAND_QOS = QoS(lockstep_depth=1000)
CLOCK_QOS = QoS(depth=1)


@dataclass(frozen=True)
class Topic:
    """One topic of the rig: relative name (``/clock`` absolute), direction, message type,
    SI unit, rate rule, QoS, what it carries; ``field``: the output field a Float64 output
    carries (for a command: the ``Commands`` field it sets); ``needs``: the rig feature it
    exists with ("" always, ``axial``, ``hydraulics``, ``motor``, ``sensors``)."""

    name: str
    direction: str
    type: str
    unit: str
    rate: str
    meaning: str
    field: str = ""
    needs: str = ""
    qos: QoS = OUTPUT_QOS


def _command(name: str, unit: str, field: str, meaning: str) -> Topic:
    return Topic(name, "subscribed", FLOAT64, unit, "as sent", meaning, field, qos=COMMAND_QOS)


def _output(name: str, unit: str, meaning: str, needs: str = "") -> Topic:
    return Topic(name, "published", FLOAT64, unit, "`publish_rate_hz`", meaning, name, needs)


#: The rig node's topics (also those of ``drill-sim simulate``'s bags), in publishing order
#: within each kind.
TOPICS: tuple[Topic, ...] = (
    _command("cmd_speed", "rad/s", "speed_setpoint",
             "top-drive speed setpoint (`ideal_speed`, `pi_speed`), \\|v\\| ≤ `drive.max_speed`"),
    _command("cmd_torque", "N·m", "torque",
             "motor torque (`torque` mode), \\|v\\| ≤ `drive.torque_limit`"),
    _command("cmd_wob", "N", "wob",
             "weight on bit, 0 to 1e8 (acts when `friction.bit_radius` > 0); rejected with "
             "`axial.enabled`, where the WOB comes from the hoist"),
    _command("cmd_block_speed", "m/s", "block_speed",
             "block speed, positive lowers, \\|v\\| ≤ `hoist.max_block_speed` (`axial.enabled` "
             "only, rejected otherwise)"),
    _command("cmd_flow_rate", "m³/s", "flow_rate",
             "the pumps' flow, 0 to `pumps.max_flow_rate`, reached at `pumps.ramp` "
             "(`hydraulics.enabled` only, rejected otherwise)"),
    _output("bit_speed", "rad/s", "exactly 0.0 while the bit sticks"),
    _output("top_drive_speed", "rad/s", "top-drive speed"),
    _output("string_torque", "N·m", "torque at the surface, m of eq. (8)"),
    _output("friction_torque", "N·m", "bit friction m_f, eqs (4)-(5)"),
    _output("bit_torque", "N·m", "Δm = m - m_f, eq. (8)"),
    _output("motor_torque", "N·m", "motor torque M"),
    Topic("joint_states", "published", JOINT_STATE, "rad, rad/s, N·m", "`publish_rate_hz`",
          "joints `top_drive` and `bit`: position = angle, velocity = speed, effort = motor "
          "torque and bit torque; with `axial.enabled` also `block` (position m, speed m/s, "
          "hook load N) and `bit_axial` (depth m, axial speed m/s, WOB N); with "
          "`motor.enabled` also the revolute `motor` (the rotor relative to its housing: "
          "angle rad, speed rad/s, torque on the rotor N·m); `header.stamp` = sim time"),
    _output("hook_load", "N", "drill-line tension", "axial"),
    _output("block_position", "m", "travelling block, grows as it lowers", "axial"),
    _output("block_speed", "m/s", "block speed in force, positive lowering", "axial"),
    _output("bit_depth", "m", "along the hole", "axial"),
    _output("hole_depth", "m", "hole depth along the hole", "axial"),
    _output("wob", "N", "bit-rock axial force", "axial"),
    _output("rop", "m/s", "rate of penetration (× 3600 for m/h)", "axial"),
    _output("depth_of_cut", "m", "per revolution, 0 while not cutting", "axial"),
    _output("flow_rate", "m³/s", "the pumps' flow", "hydraulics"),
    _output("standpipe_pressure", "Pa", "standpipe pressure: the mud column's losses plus "
            "the motor's differential pressure", "hydraulics"),
    _output("differential_pressure", "Pa", "across the mud motor", "motor"),
    _output("motor_speed", "rad/s", "the motor's rotor relative to its housing, exactly 0.0 "
            "while it stalls", "motor"),
    Topic("/clock", "published", CLOCK, "s", "every publish period",
          "sim time, while `publish_clock` is true", qos=CLOCK_QOS),
    Topic("diagnostics", "published", DIAGNOSTIC_ARRAY, "", "1 Hz",
          "see [Diagnostics](#diagnostics)"),
)


def _scalars(needs: str) -> dict[str, str]:
    return {t.name: t.field for t in TOPICS
            if t.direction == "published" and t.type == FLOAT64 and t.needs == needs}


#: Command topic -> the ``Commands`` field it sets.
COMMANDS: dict[str, str] = {t.name: t.field for t in TOPICS if t.direction == "subscribed"}
#: The command topics, whose rejections are counted one by one.
COMMAND_TOPICS = tuple(COMMANDS)
#: Float64 output topics of every rig (relative names) and the output field each carries.
SCALAR_TOPICS = _scalars("")
#: ... with ``axial.enabled``, ``hydraulics.enabled`` and ``motor.enabled``.
AXIAL_TOPICS = _scalars("axial")
HYDRAULIC_TOPICS = _scalars("hydraulics")
MOTOR_TOPICS = _scalars("motor")

#: joint_states: (joint, position field, velocity field, effort field) and the feature it
#: needs; revolute joints in rad, rad/s, N·m, prismatic ones in m, m/s, N.
JOINTS: tuple[tuple[tuple[str, str, str, str], str], ...] = (
    (("top_drive", "top_drive_angle", "top_drive_speed", "motor_torque"), ""),
    (("bit", "bit_angle", "bit_speed", "bit_torque"), ""),
    (("block", "block_position", "block_speed", "hook_load"), "axial"),
    (("bit_axial", "bit_depth", "bit_axial_speed", "wob"), "axial"),
    (("motor", "motor_angle", "motor_speed", "rotor_torque"), "motor"),
)
JOINT_NAMES = tuple(j[0] for j, needs in JOINTS if not needs)


def scalar_topics(axial: bool, hydraulics: bool = False, motor: bool = False
                  ) -> dict[str, str]:
    """The Float64 output topics of a rig with or without axial dynamics, hydraulics and a
    motor (each needs the one before) and the field each carries."""
    out = dict(SCALAR_TOPICS)
    for on, topics in ((axial, AXIAL_TOPICS), (hydraulics, HYDRAULIC_TOPICS),
                       (motor, MOTOR_TOPICS)):
        if on:
            out.update(topics)
    return out


def joints(axial: bool, motor: bool = False) -> tuple[tuple[str, ...], tuple[str, ...],
                                                      tuple[str, ...], tuple[str, ...]]:
    """(names, position fields, velocity fields, effort fields) of joint_states."""
    has = {"": True, "axial": axial, "motor": axial and motor}
    names, position, velocity, effort = zip(*(j for j, needs in JOINTS if has[needs]),
                                            strict=True)
    return names, position, velocity, effort


@dataclass(frozen=True)
class Channel:
    """A surface sensor channel, published on ``surface/<name>``: the exact output field it
    measures (its name), SI unit, the feature it needs (``axial``, ``hydraulics``, ``motor``
    or ""), the defaults of ``sensors.<name>.*`` (noise std and resolution in the unit, rate
    in Hz, delay and filter time constant in s; sources in docs/sensors.md), the WITS record 01
    item it fills ("" for none) and the controller measurement it is under
    ``measurements: surface`` ("" for none)."""

    name: str
    unit: str
    needs: str
    noise: float
    resolution: float
    rate_hz: float
    delay: float
    filter: float
    wits: str = ""
    measurement: str = ""

    @property
    def topic(self) -> str:
        """Its relative topic name."""
        return f"surface/{self.name}"


#: The surface channels in order (a channel's index seeds its noise generator).
SURFACE_CHANNELS: tuple[Channel, ...] = (
    Channel("hook_load", "N", "axial", 2.0e3, 100.0, 50.0, 0.06, 0.1, "0114", "hook_load"),
    Channel("string_torque", "N*m", "", 200.0, 10.0, 50.0, 0.02, 0.05, "0118",
            "string_torque"),
    Channel("top_drive_speed", "rad/s", "", 0.01, 0.001, 50.0, 0.02, 0.05, "0120",
            "top_drive_speed"),
    Channel("block_position", "m", "axial", 5.0e-4, 1.0e-4, 50.0, 0.02, 0.0, "0112"),
    Channel("standpipe_pressure", "Pa", "hydraulics", 2.0e4, 1.0e3, 50.0, 0.06, 0.1, "0121",
            "standpipe_pressure"),
    Channel("flow_rate", "m^3/s", "hydraulics", 2.0e-4, 1.0e-5, 10.0, 0.5, 1.0, "0130"),
)


@dataclass(frozen=True)
class FrameValue:
    """A value the mud-pulse telemetry frame can carry, published on ``downhole/<name>``:
    the statistic over the frame window (``mean``, ``min``, ``max`` or ``ssi``, the
    stick-slip index (max - min)/(2·mean)) of an exact output field, the feature it needs,
    the parameter holding the top of its range (None: [0, 2]), its unit, its bits in the
    default frame and the controller measurement it is ("" for none)."""

    name: str
    statistic: str
    field: str
    needs: str
    range: str | None
    unit: str
    bits: int
    measurement: str = ""


#: The telemetry frame's values, in the order of the default frame.
FRAME_VALUES: tuple[FrameValue, ...] = (
    FrameValue("bit_speed_avg", "mean", "bit_speed", "", "telemetry.speed_max", "rad/s", 8),
    FrameValue("bit_speed_min", "min", "bit_speed", "", "telemetry.speed_max", "rad/s", 8),
    FrameValue("bit_speed_max", "max", "bit_speed", "", "telemetry.speed_max", "rad/s", 8),
    FrameValue("wob", "mean", "wob", "axial", "telemetry.wob_max", "N", 10, "wob"),
    FrameValue("torque", "mean", "friction_torque", "", "telemetry.torque_max", "N*m", 10),
    FrameValue("ssi", "ssi", "bit_speed", "", None, "", 6),
)


@dataclass(frozen=True)
class MemoryChannel:
    """An exact bit channel the downhole memory stores, on ``downhole_memory/<name>``."""

    name: str
    field: str
    needs: str
    unit: str


MEMORY_CHANNELS: tuple[MemoryChannel, ...] = (
    MemoryChannel("bit_speed", "bit_speed", "", "rad/s"),
    MemoryChannel("torque", "friction_torque", "", "N·m"),
    MemoryChannel("wob", "wob", "axial", "N"),
)


def _needs(needs: str) -> str:
    return "`sensors.enabled`" + (f" and `{needs}.enabled`" if needs else "")


def instrument_topic_specs() -> tuple[Topic, ...]:
    """The instruments' topics (``sensors.enabled``), from the channel tables above."""
    return (
        *(Topic(c.topic, "published", FLOAT64, c.unit, f"`sensors.{c.name}.rate_hz`",
                f"the surface sensor of `{c.name}`: filtered, noisy, quantised, delayed; with "
                f"{_needs(c.needs)}", c.name, "sensors") for c in SURFACE_CHANNELS),
        *(Topic(f"downhole/{v.name}", "published", FLOAT64, v.unit, "when a frame is decoded",
                f"mud-pulse telemetry: the {v.statistic} of `{v.field}` over the frame's window, "
                f"{v.bits} bits by default; with {_needs(v.needs)}, when in `telemetry.frame`",
                v.field, "sensors") for v in FRAME_VALUES),
        Topic("downhole/frame_age", "published", FLOAT64, "s", "when a frame is decoded",
              "how old the frame's newest measurement is when it is decoded; with "
              f"{_needs('')}", "", "sensors"),
        *(Topic(f"downhole_memory/{c.name}", "published", FLOAT64, c.unit,
                "`downhole_memory.rate_hz`", f"the downhole memory's exact `{c.field}`, for "
                f"analysis after the run; with {_needs(c.needs)}", c.field, "sensors")
          for c in MEMORY_CHANNELS),
    )
