#!/usr/bin/env python3
"""Write docs/development.md's generated tables: the package's layout, its parameter tables
and the repository's generated files.

    python tools/development_tables.py           # rewrite docs/development.md in place
    python tools/development_tables.py --check   # exit 1 if the page is out of date

``package layout``: each subpackage of ``drill_sim_ros`` with its modules and each
top-level module, with the first sentence of its docstring. ``parameter tables``: every
module-level ``*_PARAMETERS`` / ``PARAMETERS`` assignment of a
``ParamSpec`` table in ``drill_sim_ros/`` (found with ``ast``, so a new table appears
without editing this file), with its size, the node that declares it (directly or through a
table that includes it) and the docs blocks that list all its rows. ``generated files``:
:data:`GENERATED`; ``test/project/test_development_tables.py`` checks that it names every
generated block of the docs and every generator in ``tools/``.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import re
import sys
from pathlib import Path

from drill_sim_ros.paramspec import ParamSpec, markdown_table

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "development.md"
PACKAGE = ROOT / "drill_sim_ros"
BLOCK = re.compile(r"<!-- BEGIN (.+?) -->\n(.*?)<!-- END \1 -->", re.S)

#: The generated files: (what, generated from, by, checked by). ``what`` names each
#: generated docs block as ``page (block)``.
GENERATED: tuple[tuple[str, str, str, str], ...] = (
    ("`docs/parameters.md` (rig parameters, controller parameters), `docs/sensors.md` "
     "(sensors parameters, telemetry parameters, measurements parameters), `docs/nodes.md` "
     "(policy parameters)", "the parameter tables in the code",
     "`python tools/parameter_tables.py`", "`test/project/test_package.py` (`--check`)"),
    ("`docs/nodes.md` (rig topics), `docs/sensors.md` (instrument topics)",
     "`drill_sim_ros/catalogue.py`", "`python tools/topic_table.py`",
     "`test/test_catalogue.py` (`--check`)"),
    ("`docs/wits.md` (wits units, wits parameters)", "`wits/record.py`'s `unit_table` and "
     "`WITS_PARAMETERS`", "the same functions (no script)", "`test/wits/test_docs.py`"),
    ("`docs/sensors.md` (telemetry table)", "offline closed loops on "
     "`config/drilling_vertical.yaml`", "`python tools/telemetry_table.py`",
     "`test/project/test_telemetry_table.py` (`--check`)"),
    ("`docs/development.md` (package layout, parameter tables, generated files)",
     "the package's modules and docstrings, the parameter tables in the code and this list",
     "`python tools/development_tables.py`",
     "`test/project/test_development_tables.py` (`--check`)"),
    ("`docs/performance.md` (headline figures, results table)",
     "the committed `bench/results/latest.json`", "`python tools/performance_tables.py`",
     "`test/project/test_performance_tables.py`"),
    ("`foxglove/drill_sim_ros.json`", "`drill_sim_ros/layout.py`",
     "`python tools/foxglove_layout.py`", "`test/nodes/foxglove/test_foxglove_layout.py`"),
    ("`drill_sim_ros/bag/definitions/`", "the installed ROS 2 Jazzy message definitions",
     "`python tools/carry_msgdefs.py`", "`test/bag/test_bag_msgdefs.py`"),
    ("`test/data/golden_lockstep/`", "a lockstep rig driven by a fixed command sequence",
     "`tools/isolated .venv/bin/python test/data/make_golden_bag.py`",
     "`test/nodes/replay/test_replay_golden.py`"),
    ("`docs/telemetry.png`, `docs/motor_drilling.png`, `docs/regenerative.png`",
     "offline runs of the package", "`python tools/telemetry_figure.py`, "
     "`python tools/motor_figure.py`, `python tools/regenerative_figure.py`",
     "not compared (figures)"),
)


def table_names() -> list[tuple[str, str]]:
    """(module, name) of every module-level ParamSpec table assignment, in file order."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts)
        for node in tree.body:
            targets = (node.targets if isinstance(node, ast.Assign) else
                       [node.target] if isinstance(node, ast.AnnAssign) else [])
            for target in targets:
                if isinstance(target, ast.Name) and (target.id == "PARAMETERS"
                                                     or target.id.endswith("_PARAMETERS")):
                    found.append((module, target.id))
    return found


def _specs(value: object) -> tuple[ParamSpec, ...]:
    specs = tuple(value.values() if isinstance(value, dict) else value)
    if not specs or not all(isinstance(s, ParamSpec) for s in specs):
        raise SystemExit(f"development_tables: {value!r:.60} is not a ParamSpec table")
    return specs


def _declaring_nodes() -> dict[str, str]:
    """Table name -> the node module that imports it (the node declares it)."""
    out = {}
    for path in sorted((PACKAGE / "nodes").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                for alias in node.names:
                    if alias.name.endswith("PARAMETERS"):
                        out[alias.name] = path.stem
    return out


def _doc_blocks() -> dict[str, str]:
    """```page` (block)`` -> text, of every generated block in README.md and docs/*.md."""
    out = {}
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for match in BLOCK.finditer(page.read_text(encoding="utf-8")):
            out[f"`{page.relative_to(ROOT)}` ({match[1]})"] = match[2]
    return out


def parameter_tables() -> str:
    """The Markdown table of the package's parameter tables."""
    tables = {name: (module, _specs(getattr(importlib.import_module(module), name)))
              for module, name in table_names()}
    nodes, blocks = _declaring_nodes(), _doc_blocks()
    rows = ["| table | module | parameters | node | listed in |", "|---|---|---|---|---|"]
    for name, (module, specs) in tables.items():
        names = {s.name for s in specs}
        holders = [other for other, (_, o) in tables.items()
                   if other in nodes and names <= {s.name for s in o}]
        node = ", ".join(f"`{nodes[h]}`" for h in holders) or "-"
        lines = markdown_table(specs).splitlines()[2:]
        listed = [where for where, text in blocks.items()
                  if all(line in text.splitlines() for line in lines)]
        rows.append(f"| `{name}` | `{module.replace('.', '/')}.py` | {len(specs)} | {node} | "
                    f"{', '.join(listed) or '-'} |")
    return "\n".join(rows) + "\n"


def _summary(path: Path) -> str:
    """The first sentence of a module's docstring, in Markdown."""
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    paragraph = " ".join(doc.split("\n\n")[0].split())
    sentence = re.split(r"(?<=\.)\s+(?=[A-Z`])", paragraph)[0]  # not after "Fig. 5"
    return re.sub(r":\w+:`~?([^`]+)`", r"`\1`", sentence.replace("``", "`"))


def package_layout() -> str:
    """The Markdown table of the package: each subpackage with its modules, each top-level
    module, with the first sentence of its docstring."""
    rows = ["| where | what |", "|---|---|"]
    for init in sorted(PACKAGE.glob("*/__init__.py")):
        modules = sorted(p.stem for p in init.parent.glob("*.py") if p.stem != "__init__")
        rows.append(f"| `drill_sim_ros/{init.parent.name}/` | {_summary(init)} Modules: "
                    + ", ".join(f"`{m}`" for m in modules) + " |")
    for module in sorted(PACKAGE.glob("*.py")):
        if module.stem != "__init__":
            rows.append(f"| `drill_sim_ros/{module.name}` | {_summary(module)} |")
    return "\n".join(rows) + "\n"


def generated_files() -> str:
    """The Markdown table of :data:`GENERATED`."""
    rows = ["| file | generated from | by | checked by |", "|---|---|---|---|"]
    rows += [f"| {what} | {source} | {by} | {check} |" for what, source, by, check in GENERATED]
    return "\n".join(rows) + "\n"


def render(text: str) -> str:
    """``text`` (of docs/development.md) with both blocks replaced by what the code gives."""
    for name, body in (("package layout", package_layout()),
                       ("parameter tables", parameter_tables()),
                       ("generated files", generated_files())):
        pattern = re.compile(rf"(<!-- BEGIN {name} -->\n)(.*?)(<!-- END {name} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"development_tables: no '{name}' markers in docs/development.md")
        text = pattern.sub(lambda m, b=body: m[1] + b + m[3], text)
    return text


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    args = parser.parse_args()
    text = PAGE.read_text(encoding="utf-8")
    new = render(text)
    if new == text:
        return 0
    if args.check:
        print("docs/development.md: the generated tables are out of date: run "
              "python tools/development_tables.py", file=sys.stderr)
        return 1
    PAGE.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
