"""docs/development.md's generated tables (``tools/development_tables.py``) are current, the
list of generated files names every generated docs block, every generator in ``tools/`` and
tests that exist, and every parameter table of the package is listed in the docs."""

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "development_tables.py"
_spec = importlib.util.spec_from_file_location("development_tables", TOOL)
tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tables)
#: Tools that write no file: the interface build (into the venv) and the marked-block
#: rewriting that the table generators share.
NOT_GENERATORS = {"build_interfaces.py", "marked_tables.py"}


def test_the_page_is_current():
    run = subprocess.run([sys.executable, str(TOOL), "--check"], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 0, run.stderr


def _listed_blocks() -> set[str]:
    """```page` (block)`` of each block the GENERATED list names."""
    out = set()
    for what, *_ in tables.GENERATED:
        for page, blocks in re.findall(r"`([^`]+\.md)` \(([^)]+)\)", what):
            out |= {f"`{page}` ({block})" for block in blocks.split(", ")}
    return out


def test_every_generated_block_is_listed():
    assert set(tables._doc_blocks()) == _listed_blocks()


def test_every_generator_and_test_named_exists():
    named = " ".join(by for _, _, by, _ in tables.GENERATED)
    generators = {p.name for p in (ROOT / "tools").glob("*.py")} - NOT_GENERATORS
    assert {g for g in generators if f"tools/{g}" not in named} == set()
    for *_, checked in tables.GENERATED:
        for path in re.findall(r"`(test/[^`]+\.py)`", checked):
            assert (ROOT / path).is_file(), path


def test_every_parameter_table_is_in_the_docs():
    rows = tables.parameter_tables().splitlines()[2:]
    assert len(rows) == len(tables.table_names()) >= 9
    assert [row for row in rows if row.endswith("| - |")] == []
