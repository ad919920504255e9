#!/usr/bin/env python3
"""Write the parameter tables of docs/parameters.md, docs/sensors.md and docs/nodes.md from
the parameter specifications.

    python tools/parameter_tables.py           # rewrite the pages in place
    python tools/parameter_tables.py --check   # exit 1 if a page is out of date

Each table sits between ``<!-- BEGIN NAME parameters -->`` and ``<!-- END NAME
parameters -->`` (NAME is ``rig`` or ``controller`` in parameters.md; ``sensors``,
``telemetry`` or ``measurements`` in sensors.md; ``policy`` in nodes.md); the text between is
``drill_sim_ros.paramspec.markdown_table`` of that table, so the manual lists exactly the
names, types, units, defaults and ranges the nodes declare and ``drill-sim`` accepts.
"""

from __future__ import annotations

import sys

from marked_tables import ROOT, main

from drill_sim_ros.control import CONTROLLER_PARAMETERS
from drill_sim_ros.control.measurements import MEASUREMENT_PARAMETERS
from drill_sim_ros.control.policy import POLICY_PARAMETERS
from drill_sim_ros.paramspec import markdown_table
from drill_sim_ros.physics.sensors import SENSOR_PARAMETERS
from drill_sim_ros.physics.telemetry import TELEMETRY_PARAMETERS
from drill_sim_ros.rig_parameters import RIG_PARAMETERS

PAGES = {
    ROOT / "docs" / "parameters.md": {"rig": markdown_table(RIG_PARAMETERS),
                                      "controller": markdown_table(CONTROLLER_PARAMETERS)},
    ROOT / "docs" / "sensors.md": {"sensors": markdown_table(SENSOR_PARAMETERS),
                                   "telemetry": markdown_table(TELEMETRY_PARAMETERS),
                                   "measurements": markdown_table(MEASUREMENT_PARAMETERS)},
    ROOT / "docs" / "nodes.md": {"policy": markdown_table(POLICY_PARAMETERS)},
}

if __name__ == "__main__":
    sys.exit(main(PAGES, "parameters", "parameter_tables", __doc__.splitlines()[0]))
