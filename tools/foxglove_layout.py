#!/usr/bin/env python3
"""Write the shipped Foxglove layout from :mod:`drill_sim_ros.layout`.

    python tools/foxglove_layout.py           # rewrite foxglove/drill_sim_ros.json
    python tools/foxglove_layout.py --check   # exit 1 if the file is out of date
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drill_sim_ros import layout

LAYOUT = Path(__file__).resolve().parents[1] / "foxglove" / "drill_sim_ros.json"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    args = parser.parse_args()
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
