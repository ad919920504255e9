"""The shipped Foxglove layout ``foxglove/drill_sim_ros.json``, built with foxglove-sdk's typed
layout classes (:mod:`foxglove.layouts`, the layout format the Foxglove SDK documents).

It reads the same on the live bridge and on any bag the recorder or ``drill-sim simulate``
wrote: bit and top-drive speed with the ``cmd_speed`` setpoint (rad/s), surface string torque
and friction torque (N·m), a stuck/slipping state-transition row (the bit speed is exactly 0.0
while stuck), the phase plane (twist φ_top - φ_bit in rad against bit speed in rad/s, from
``/joint_states`` through a user script), the diagnostics, a publish panel for ``cmd_speed``,
a plot of WOB (``cmd_wob``) with hook load, ROP and depth when a rig publishes them, and a
row with one plot per surface channel of :data:`drill_sim_ros.catalogue.SURFACE_CHANNELS`,
its exact topic beside its sensor's reading (``sensors.enabled``).

``python tools/foxglove_layout.py`` rewrites the file (``--check`` compares).
"""

from __future__ import annotations

import json

import foxglove.layouts as fl

from . import catalogue

__all__ = ["PHASE_PLANE_TOPIC", "PLANNED_TOPICS", "build", "text"]

#: Output of the layout's user script (Foxglove requires the /studio_script/ prefix).
PHASE_PLANE_TOPIC = "/studio_script/phase_plane"
#: The hoisting plot's topics beside cmd_wob (hook load, N; rate of penetration, m/s; hole
#: depth, m).
HOISTING = ("/hook_load", "/rop", "/hole_depth")
#: Topics the layout plots that the rig publishes only with ``axial.enabled``,
#: ``hydraulics.enabled`` or ``sensors.enabled``: their series stay empty on a rig without.
PLANNED_TOPICS = tuple(dict.fromkeys((
    *HOISTING, *(f"/{c.name}" for c in catalogue.SURFACE_CHANNELS if c.needs),
    *(f"/{c.topic}" for c in catalogue.SURFACE_CHANNELS))))

_PHASE_PLANE_SCRIPT = f"""\
// Phase plane of the drill string: twist (rad) = top-drive angle - bit angle, against the
// bit speed (rad/s), from the rig's joint states (joints top_drive, bit).
import {{ Input }} from "./types";

export const inputs = ["/joint_states"];
export const output = "{PHASE_PLANE_TOPIC}";

type Output = {{ twist: number; bit_speed: number }};

export default function script(event: Input<"/joint_states">): Output {{
  const position = event.message.position;
  return {{ twist: position[0] - position[1], bit_speed: event.message.velocity[1] }};
}}
"""


def _plot(title: str, y_label: str, *series: tuple[str, str]) -> fl.PlotPanel:
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=path, label=label, timestamp_method="receiveTime")
               for path, label in series],
        y_axis_label=y_label, show_legend=True, legend_display="floating", is_synced=True,
        x_axis_val="timestamp"))


def _split(direction: str, *items: tuple[float, fl.Content]) -> fl.SplitContainer:
    return fl.SplitContainer(direction=direction, items=[
        fl.SplitItem(proportion=p, content=c) for p, c in items])


def build() -> fl.Layout:
    """The layout: four rows (speeds | torques; stuck/slipping; phase plane | WOB and
    hoisting | diagnostics over the cmd_speed publish panel; the surface channels)."""
    speeds = _plot("Speeds", "rad/s", ("/bit_speed.data", "bit speed"),
                   ("/top_drive_speed.data", "top-drive speed"),
                   ("/cmd_speed.data", "setpoint (cmd_speed)"))
    torques = _plot("Torques", "N·m", ("/string_torque.data", "surface string torque"),
                    ("/friction_torque.data", "bit friction torque"))
    state = fl.StateTransitionsPanel(title="Bit stuck / slipping", config=fl.StateTransitionsConfig(
        is_synced=True, paths=[fl.StateTransitionsSeries(
            value="/bit_speed.data", label="bit", timestamp_method="receiveTime",
            custom_states=fl.StateTransitionsRangeCustomStates(
                states=[fl.StateTransitionsRangeCustomState(value=0.0, operator="=",
                                                            label="stuck", color="#d62728")],
                otherwise=fl.StateTransitionsBaseCustomState(label="slipping",
                                                             color="#2ca02c")))]))
    phase = fl.PlotPanel(title="Phase plane", config=fl.PlotConfig(
        x_axis_val="custom", x_axis_label="twist φ_top - φ_bit (rad)",
        y_axis_label="bit speed (rad/s)", time_range="all", show_legend=False,
        paths=[fl.PlotSeries(value=f"{PHASE_PLANE_TOPIC}.bit_speed",
                             x_value_path=f"{PHASE_PLANE_TOPIC}.twist", label="bit",
                             timestamp_method="receiveTime")]))
    hoisting = _plot("WOB and hoisting (when published)", "N, m/s, m",
                     ("/cmd_wob.data", "WOB command (N)"),
                     *((f"{t}.data", t.lstrip("/").replace("_", " ")) for t in HOISTING))
    diagnostics = fl.DiagnosticsSummaryPanel(
        title="Diagnostics", config=fl.DiagnosticsSummaryConfig(topic_to_render="/diagnostics",
                                                                sort_by_level=True))
    publish = fl.PublishPanel(title="Set cmd_speed (rad/s)", config=fl.PublishConfig(
        topic_name="/cmd_speed", datatype="std_msgs/msg/Float64", button_text="Publish",
        advanced_view=True, value=json.dumps({"data": 50.0})))
    surface = [_plot(f"{c.name} ({c.unit})", c.unit, (f"/{c.name}.data", "exact"),
                     (f"/{c.topic}.data", "surface sensor"))
               for c in catalogue.SURFACE_CHANNELS]
    return fl.Layout(
        content=_split("column",
                       (3, _split("row", (1, speeds), (1, torques))),
                       (1, state),
                       (3, _split("row", (1, phase), (1, hoisting),
                                  (1, _split("column", (2, diagnostics), (1, publish))))),
                       (2, _split("row", *((1, plot) for plot in surface)))),
        user_scripts={"phase_plane": fl.UserScript(name="phase plane",
                                                   source_code=_PHASE_PLANE_SCRIPT)})


def text() -> str:
    """The layout file's text: the SDK's JSON, indented, with a final newline."""
    return json.dumps(json.loads(build().to_json()), indent=2, ensure_ascii=False) + "\n"
