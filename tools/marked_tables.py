"""Tables generated into the docs between markers: the shared part of
``tools/parameter_tables.py`` and ``tools/topic_table.py``.

A table named NAME of kind KIND sits between ``<!-- BEGIN NAME KIND -->`` and
``<!-- END NAME KIND -->``; :func:`render` replaces the text between, :func:`main` rewrites
the pages or, with ``--check``, exits 1 naming each page that is out of date.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def render(text: str, tables: dict[str, str], kind: str, page: Path, tool: str) -> str:
    """``text`` (of ``page``) with each marked table NAME replaced by ``tables[NAME]``."""
    for name, table in tables.items():
        pattern = re.compile(rf"(<!-- BEGIN {name} {kind} -->\n)(.*?)(<!-- END {name} "
                             rf"{kind} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"{tool}: no '{name} {kind}' markers in "
                             f"{page.relative_to(ROOT)}")
        text = pattern.sub(lambda m, t=table: m[1] + t + m[3], text)
    return text


def main(pages: dict[Path, dict[str, str]], kind: str, tool: str, description: str) -> int:
    """Rewrite every page's tables of ``kind``, or check them (``--check``)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    args = parser.parse_args()
    stale = []
    for page, tables in pages.items():
        text = page.read_text(encoding="utf-8")
        new = render(text, tables, kind, page, tool)
        if new == text:
            continue
        if args.check:
            stale.append(page)
        else:
            page.write_text(new, encoding="utf-8")
    for page in stale:
        print(f"{page.relative_to(ROOT)}: the {kind} tables are out of date: run "
              f"python tools/{tool}.py", file=sys.stderr)
    return 1 if stale else 0
