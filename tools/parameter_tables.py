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

import argparse
import re
import sys
from pathlib import Path

from drill_sim_ros.control import CONTROLLER_PARAMETERS
from drill_sim_ros.control.measurements import MEASUREMENT_PARAMETERS
from drill_sim_ros.control.policy import POLICY_PARAMETERS
from drill_sim_ros.paramspec import markdown_table
from drill_sim_ros.physics.sensors import SENSOR_PARAMETERS
from drill_sim_ros.physics.telemetry import TELEMETRY_PARAMETERS
from drill_sim_ros.rig_parameters import RIG_PARAMETERS

ROOT = Path(__file__).resolve().parents[1]
PAGES = {
    ROOT / "docs" / "parameters.md": {"rig": RIG_PARAMETERS,
                                      "controller": CONTROLLER_PARAMETERS},
    ROOT / "docs" / "sensors.md": {"sensors": SENSOR_PARAMETERS,
                                   "telemetry": TELEMETRY_PARAMETERS,
                                   "measurements": MEASUREMENT_PARAMETERS},
    ROOT / "docs" / "nodes.md": {"policy": POLICY_PARAMETERS},
}


def render(text: str, tables: dict = PAGES[ROOT / "docs" / "parameters.md"],
           page: Path = ROOT / "docs" / "parameters.md") -> str:
    """``text`` (of ``page``) with every marked table replaced by the one the code gives."""
    for name, specs in tables.items():
        pattern = re.compile(rf"(<!-- BEGIN {name} parameters -->\n)(.*?)(<!-- END {name} "
                             rf"parameters -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"parameter_tables: no '{name} parameters' markers in "
                             f"{page.relative_to(ROOT)}")
        text = pattern.sub(lambda m, s=specs: m[1] + markdown_table(s) + m[3], text)
    return text


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    args = parser.parse_args()
    stale = []
    for page, tables in PAGES.items():
        text = page.read_text(encoding="utf-8")
        new = render(text, tables, page)
        if new == text:
            continue
        if args.check:
            stale.append(page)
        else:
            page.write_text(new, encoding="utf-8")
    for page in stale:
        print(f"{page.relative_to(ROOT)}: the parameter tables are out of date: run "
              f"python tools/parameter_tables.py", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
