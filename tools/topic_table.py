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

import argparse
import re
import sys
from pathlib import Path

from drill_sim_ros import catalogue

ROOT = Path(__file__).resolve().parents[1]
NEEDS = {"": "", "axial": "`axial.enabled`", "hydraulics": "`hydraulics.enabled`",
         "motor": "`motor.enabled`", "sensors": ""}
PAGES = {ROOT / "docs" / "nodes.md": {"rig": catalogue.TOPICS},
         ROOT / "docs" / "sensors.md": {"instrument": catalogue.instrument_topic_specs()}}


def markdown_table(topics: tuple[catalogue.Topic, ...]) -> str:
    """The table's text, one row per topic, with a final newline."""
    lines = ["| topic | direction | type | unit | rate | QoS | meaning |",
             "|---|---|---|---|---|---|---|"]
    for t in topics:
        when = f" (with {NEEDS[t.needs]} only)" if NEEDS[t.needs] else ""
        lines.append(f"| `{t.name}` | {t.direction} | `{t.type}` | {t.unit} | {t.rate} | "
                     f"{t.qos.text()} | {t.meaning}{when} |")
    return "\n".join(lines) + "\n"


def render(text: str, tables: dict, page: Path) -> str:
    """``text`` (of ``page``) with every marked table replaced by the catalogue's."""
    for name, topics in tables.items():
        pattern = re.compile(rf"(<!-- BEGIN {name} topics -->\n)(.*?)(<!-- END {name} "
                             rf"topics -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"topic_table: no '{name} topics' markers in "
                             f"{page.relative_to(ROOT)}")
        text = pattern.sub(lambda m, t=topics: m[1] + markdown_table(t) + m[3], text)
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
        print(f"{page.relative_to(ROOT)}: the topic tables are out of date: run "
              f"python tools/topic_table.py", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
