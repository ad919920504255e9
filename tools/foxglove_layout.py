#!/usr/bin/env python3
"""Write the shipped Foxglove layout from :mod:`drill_sim_ros.layout`, or draw it.

    python tools/foxglove_layout.py           # rewrite foxglove/drill_sim_ros.json
    python tools/foxglove_layout.py --check   # exit 1 if the file is out of date
    python tools/foxglove_layout.py --figure BAG OUT.png

``--figure`` draws the layout's panels in the layout file's arrangement (its split
proportions) with matplotlib from a bag: what the layout shows, not a Foxglove screenshot.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from drill_sim_ros import layout
from drill_sim_ros.bag.reader import BagReader

LAYOUT = Path(__file__).resolve().parents[1] / "foxglove" / "drill_sim_ros.json"


def boxes(node: dict, x: float, y: float, w: float, h: float):
    """(panel, (x, y, w, h)) for every panel of a content tree, y from the top, in [0, 1]."""
    if node["type"] == "panel":
        yield node, (x, y, w, h)
        return
    total = sum(item["proportion"] for item in node["items"])
    offset = 0.0
    for item in node["items"]:
        share = item["proportion"] / total
        if node["direction"] == "row":
            yield from boxes(item["content"], x + offset * w, y, share * w, h)
        else:
            yield from boxes(item["content"], x, y + offset * h, w, share * h)
        offset += share


def read_bag(path: Path) -> dict[str, np.ndarray]:
    """'/topic.data' series as (t, value) arrays, and the phase-plane script's output, from
    the Float64 topics and /joint_states of a bag (t in s from the first message)."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    series: dict[str, list] = {}
    t0 = None
    for m in BagReader(path).messages():
        t0 = m.log_time_ns if t0 is None else t0
        t = (m.log_time_ns - t0) * 1e-9
        if m.type_name == "std_msgs/msg/Float64":
            value = deserialize_message(m.data, Float64).data
            series.setdefault(f"{m.topic}.data", []).append((t, value))
        elif m.topic == "/joint_states":
            js = deserialize_message(m.data, JointState)
            series.setdefault(f"{layout.PHASE_PLANE_TOPIC}.twist", []).append(
                (t, js.position[0] - js.position[1]))
            series.setdefault(f"{layout.PHASE_PLANE_TOPIC}.bit_speed", []).append(
                (t, js.velocity[1]))
    return {k: np.array(v) for k, v in series.items()}


def draw(bag: Path, out: Path) -> None:
    """The layout's panels, arranged as in the layout file, with the bag's data."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = read_bag(bag)
    content = json.loads(LAYOUT.read_text(encoding="utf-8"))["content"]
    fig = plt.figure(figsize=(16, 10))
    pad = 0.045
    for panel, (x, y, w, h) in boxes(content, 0.0, 0.04, 1.0, 0.96):
        ax = fig.add_axes([x + pad, 1 - y - h + pad, w - 1.6 * pad, h - 1.9 * pad])
        config, title = panel["config"], panel.get("title", panel["panelType"])
        ax.set_title(f"{title}  [{panel['panelType']}]", fontsize=9, loc="left")
        if panel["panelType"] == "Plot":
            for path in config["paths"]:
                y_data = data.get(path["value"])
                if y_data is None:
                    ax.plot([], [], label=f"{path['label']} (not in this bag)")
                elif "xValuePath" in path:
                    ax.plot(data[path["xValuePath"]][:, 1], y_data[:, 1], lw=0.5)
                else:
                    ax.plot(y_data[:, 0], y_data[:, 1], lw=0.7, label=path["label"])
            ax.set_xlabel(config.get("xAxisLabel", "time (s)"), fontsize=8)
            ax.set_ylabel(config.get("yAxisLabel", ""), fontsize=8)
            if config.get("showLegend"):
                ax.legend(fontsize=7, loc="upper right")
        elif panel["panelType"] == "StateTransitions":
            series = config["paths"][0]
            t, v = data[series["value"]].T
            states = series["customStates"]
            stuck = v == states["states"][0]["value"]
            for flag, state in ((True, states["states"][0]), (False, states["otherwise"])):
                ax.fill_between(t, 0, 1, where=stuck == flag, color=state["color"], step="post",
                                label=state["label"])
            ax.set_yticks([])
            ax.set_xlabel("time (s)", fontsize=8)
            ax.legend(fontsize=7, loc="upper right", ncol=2)
        else:
            ax.set_xticks([])
            ax.set_yticks([])
            if panel["panelType"] == "Publish":
                text = (f"topic {config['topicName']}\n{config['datatype']}\n"
                        f"{config['value']}\n[ {config['buttonText']} ]")
            else:
                text = (f"{config['topicToRender']}: the rig's statuses\n(timing, stick-slip, "
                        "commands) on a live rig;\nnot in a drill-sim bag")
            ax.text(0.5, 0.5, text, ha="center", va="center",
                    fontsize=7.5, family="monospace", transform=ax.transAxes)
        ax.tick_params(labelsize=7)
    fig.suptitle(f"Layout {LAYOUT.name}, drawn with matplotlib from the bag {bag.name} "
                 "(not a Foxglove screenshot)", fontsize=11)
    fig.savefig(out, dpi=90)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    parser.add_argument("--figure", nargs=2, type=Path, metavar=("BAG", "OUT"),
                        help="draw the layout with a bag's data into OUT (PNG)")
    args = parser.parse_args()
    if args.figure:
        draw(*args.figure)
        return 0
    new = layout.text()
    if args.check:
        if not LAYOUT.exists() or LAYOUT.read_text(encoding="utf-8") != new:
            print(f"{LAYOUT.name} is out of date: run python tools/foxglove_layout.py",
                  file=sys.stderr)
            return 1
        return 0
    LAYOUT.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
