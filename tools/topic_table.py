#!/usr/bin/env python3
"""Write the topic tables of docs/nodes.md (the rig's topics) and docs/sensors.md (the
instruments' topics) from :mod:`drill_sim_ros.catalogue`.

    python tools/topic_table.py           # rewrite the pages in place
    python tools/topic_table.py --check   # exit 1 if a page is out of date

Each table sits between ``<!-- BEGIN NAME topics -->`` and ``<!-- END NAME topics -->``
(NAME is ``rig`` in nodes.md, ``instrument`` in sensors.md): one row per topic with its
direction, message type, unit, rate rule, QoS and meaning, so the manual lists exactly the
topics the rig node, ``drill-sim simulate`` and the other consumers are built from.
"""

from __future__ import annotations

import sys

from marked_tables import ROOT, main

from drill_sim_ros import catalogue

NEEDS = {"": "", "axial": "`axial.enabled`", "hydraulics": "`hydraulics.enabled`",
         "motor": "`motor.enabled`", "sensors": ""}


def markdown_table(topics: tuple[catalogue.Topic, ...]) -> str:
    """The table's text, one row per topic, with a final newline."""
    lines = ["| topic | direction | type | unit | rate | QoS | meaning |",
             "|---|---|---|---|---|---|---|"]
    for t in topics:
        when = f" (with {NEEDS[t.needs]} only)" if NEEDS[t.needs] else ""
        lines.append(f"| `{t.name}` | {t.direction} | `{t.type}` | {t.unit} | {t.rate} | "
                     f"{t.qos.text()} | {t.meaning}{when} |")
    return "\n".join(lines) + "\n"


PAGES = {ROOT / "docs" / "nodes.md": {"rig": markdown_table(catalogue.TOPICS)},
         ROOT / "docs" / "sensors.md": {
             "instrument": markdown_table(catalogue.instrument_topic_specs())}}

if __name__ == "__main__":
    sys.exit(main(PAGES, "topics", "topic_table", __doc__.splitlines()[0]))
