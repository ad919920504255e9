"""The results directory: ``results.csv`` grows by a chunk of rows at a time (flushed to
disk), so an interrupted sweep keeps what finished and a re-run skips it. ``sweep.json``
names the sweep the directory holds; a different sweep is refused.

Floats are written with ``repr`` (shortest round trip), so the CSV holds every metric
bit for bit; NaN is an empty cell.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import Any

from .spec import Sweep, SweepError

__all__ = ["MAP", "PARQUET", "RESULTS", "SWEEP_JSON", "ResultStore"]

RESULTS = "results.csv"
PARQUET = "results.parquet"
SWEEP_JSON = "sweep.json"
MAP = "map.png"


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


class ResultStore:
    """Rows of one sweep in ``directory``; ``done`` holds the finished case ids."""

    def __init__(self, directory: str | Path, sweep: Sweep, columns: list[str]) -> None:
        self.dir = Path(directory)
        self.sweep = sweep
        self.columns = columns
        self.done: dict[int, list[str]] = {}
        self._open()

    def _open(self) -> None:
        d = self.dir
        if d.exists() and not d.is_dir():
            raise SweepError(f"--out: {str(d)!r} is not a directory")
        if not d.parent.is_dir():
            raise SweepError(f"--out: directory {str(d.parent)!r} does not exist")
        meta = d / SWEEP_JSON
        if d.is_dir() and any(d.iterdir()):
            if not meta.is_file():
                raise SweepError(f"--out: {str(d)!r} is not empty and holds no sweep "
                                 f"({SWEEP_JSON} missing)")
            try:
                held = json.loads(meta.read_text(encoding="utf-8"))["fingerprint"]
            except (OSError, ValueError, KeyError, TypeError):
                raise SweepError(f"--out: {meta} is unreadable") from None
            if held != self.sweep.fingerprint():
                raise SweepError(f"--out: {str(d)!r} holds a different sweep "
                                 f"({held}, this one is {self.sweep.fingerprint()}); "
                                 f"choose another directory")
            self._read_rows()
        d.mkdir(exist_ok=True)
        self._rewrite()

    def _read_rows(self) -> None:
        """Keep the complete rows of an earlier run (the last line may be cut short)."""
        path = self.dir / RESULTS
        if not path.is_file():
            return
        text = path.read_text(encoding="utf-8")
        if not text.endswith("\n"):
            text = text[: text.rfind("\n") + 1]
        rows = list(csv.reader(io.StringIO(text)))
        if not rows or rows[0] != self.columns:
            return
        for row in rows[1:]:
            if len(row) == len(self.columns) and row[0].isdigit():
                self.done[int(row[0])] = row

    def _rewrite(self) -> None:
        path = self.dir / RESULTS
        tmp = path.with_suffix(".csv.tmp")
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(self.columns)
            writer.writerows(self.done[k] for k in sorted(self.done))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)

    def write_meta(self, meta: dict[str, Any]) -> None:
        """(Re)write ``sweep.json`` (first before any case runs: it names the sweep)."""
        doc = {"fingerprint": self.sweep.fingerprint(), **meta}
        tmp = self.dir / (SWEEP_JSON + ".tmp")
        tmp.write_text(json.dumps(doc, indent=2, allow_nan=False) + "\n", encoding="utf-8")
        os.replace(tmp, self.dir / SWEEP_JSON)

    def add(self, rows: list[dict[str, Any]]) -> None:
        """Append finished rows and flush them to disk."""
        cells = [[_cell(row[c]) for c in self.columns] for row in rows]
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(cells)
        with open(self.dir / RESULTS, "a", encoding="utf-8", newline="") as f:
            f.write(buf.getvalue())
            f.flush()
            os.fsync(f.fileno())
        for row, line in zip(rows, cells, strict=True):
            self.done[int(row["case"])] = line

    def finish(self) -> dict[str, list[Any]]:
        """Sort ``results.csv`` by case id, write ``results.parquet``; the typed table."""
        self._rewrite()
        table = self.table()
        _write_parquet(table, self.dir / PARQUET)
        return table

    def table(self) -> dict[str, list[Any]]:
        """The finished rows as typed columns (ints, floats with NaN, strings)."""
        rows = [self.done[k] for k in sorted(self.done)]
        out: dict[str, list[Any]] = {}
        for i, name in enumerate(self.columns):
            cells = [row[i] for row in rows]
            if name == "case":
                out[name] = [int(c) for c in cells]
            elif name in self.sweep.axes:
                kinds = {type(v) for v in self.sweep.axes[name]}
                if kinds <= {int, float}:
                    out[name] = [float(c) for c in cells]
                elif kinds == {bool}:
                    out[name] = [c == "true" for c in cells]
                else:
                    out[name] = cells
            elif name in ("initial", "error"):
                out[name] = cells
            else:
                out[name] = [float(c) if c else math.nan for c in cells]
        return out


def _write_parquet(table: dict[str, list[Any]], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    tmp = path.with_suffix(".parquet.tmp")
    pq.write_table(pa.table(table), tmp)
    os.replace(tmp, path)

