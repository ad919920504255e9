"""``drill-sim sweep SWEEP.yaml --out DIR``: check, split into chunks, run, store, draw.

    drill-sim sweep SWEEP.yaml --out DIR [--workers N] [--scheduler ADDRESS|local]
                    [--chunk-size N]
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import __version__
from ..physics.warmup import NOTICE_AFTER
from .cases import metric_names
from .engines import EngineLostError, dask_client, dask_engine, local_pool
from .spec import Sweep, SweepError, load_sweep
from .store import MAP, ResultStore

__all__ = ["MAX_CHUNK", "SweepOutcome", "chunk_size", "columns", "run_sweep", "summary_line"]

MAX_CHUNK = 64
#: Told once when no chunk has come back after NOTICE_AFTER s (``{size}``: cases per chunk).
WAITING = ("no results yet: a worker compiles the physics kernels on the first run of a "
           "drive model and friction shape (numba; cached afterwards), and writes a chunk's "
           "rows when its {size} cases are done ...")


def chunk_size(pending: int, workers: int) -> int:
    """About eight chunks per worker (so a lost one costs little), at most MAX_CHUNK."""
    return max(1, min(MAX_CHUNK, math.ceil(pending / (8 * max(1, workers)))))


def columns(sweep: Sweep) -> list[str]:
    """``results.csv``'s header."""
    return ["case", *sweep.axes, "initial", *metric_names(sweep), "error"]


@dataclass
class SweepOutcome:
    """What ``run_sweep`` did: ``sweep.json``'s content, the results table, and why the
    workers were lost (None if they were not)."""

    meta: dict[str, Any]
    table: dict[str, list[Any]]
    lost: str | None


def run_sweep(path: str | Path, out: str | Path, workers: int | None = None,
              scheduler: str | None = None, chunk: int | None = None,
              progress: bool = False,
              notice: Callable[[str], object] | None = None) -> SweepOutcome:
    """Run (or continue) a sweep into ``out``; raises SweepError for bad input.
    ``notice(WAITING)`` is called from a timer thread if the first chunk takes longer than
    NOTICE_AFTER s."""
    sweep = load_sweep(path)
    if workers is not None and workers < 1:
        raise SweepError(f"--workers: must be >= 1, got {workers}")
    if chunk is not None and chunk < 1:
        raise SweepError(f"--chunk-size: must be >= 1, got {chunk}")
    workers = workers or os.cpu_count() or 1
    client = cluster = None
    if scheduler is not None:  # before anything is written: a bad address writes nothing
        client, cluster = dask_client(scheduler, workers)
        workers = max(1, sum(client.nthreads().values()))
    try:
        store = ResultStore(out, sweep, columns(sweep))
    except SweepError:
        _close(client, cluster)
        raise
    pending = [c for c in sweep.cases() if c["case"] not in store.done]
    engine = "local pool" if scheduler is None else f"dask {scheduler}"
    meta: dict[str, Any] = {"sweep": sweep.resolved(), "package_version": __version__,
                            "cases": sweep.size, "engine": engine, "status": "running"}
    store.write_meta(meta)
    size = chunk or chunk_size(len(pending), workers)
    chunks = [pending[i:i + size] for i in range(0, len(pending), size)]
    bar = _bar(sweep.size, len(store.done), progress)
    lost = None
    start = time.perf_counter()
    results = (local_pool(sweep, chunks, workers) if client is None
               else dask_engine(sweep, chunks, client))
    timer = None
    if notice is not None and chunks:
        timer = threading.Timer(NOTICE_AFTER, notice, args=(WAITING.format(size=size),))
        timer.daemon = True
        timer.start()
    try:
        for rows in results:
            if timer is not None:
                timer.cancel()
            store.add(rows)
            if bar is not None:
                bar.update(len(rows))
    except EngineLostError as exc:
        lost = str(exc)
    finally:
        # The engine's own clean-up (cancel what is left, shut the pool down) here, while
        # the client is open, even if Ctrl-C came between two chunks: not when the
        # generator is collected after _close.
        results.close()
        if timer is not None:
            timer.cancel()
        wall = time.perf_counter() - start
        if bar is not None:
            bar.close()
        _close(client, cluster)
        ran = len(store.done) - (sweep.size - len(pending))
        meta.update({"workers": workers, "chunk_size": size, "wall_time_s": wall,
                     "cases_run": ran, "cases_per_s": ran / wall if wall > 0 else None,
                     "cases_done": len(store.done)})
        complete = len(store.done) == sweep.size
        meta["status"] = "complete" if complete else "incomplete"
        store.write_meta(meta)
    table = store.finish()
    failed = sum(1 for e in table["error"] if e)
    meta["failed"] = failed
    if complete:
        from .maps import draw_map

        draw_map(sweep, table, store.dir / MAP)
    store.write_meta(meta)
    return SweepOutcome(meta, table, lost)


def _close(client: Any, cluster: Any) -> None:
    if client is not None:
        client.close()
    if cluster is not None:
        cluster.close()


def _bar(total: int, done: int, enabled: bool):
    if not (enabled and sys.stderr.isatty()):
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="case", mininterval=0.2, smoothing=0.1)


def summary_line(outcome: SweepOutcome, out: str) -> str:
    """The one line printed at the end."""
    m, table = outcome.meta, outcome.table
    ssi = [v for v in table["stick_slip_index"] if not math.isnan(v)]
    sticking = sum(1 for v in ssi if v >= 0.5)
    rate = m["cases_per_s"]
    return (f"{m['cases_done']} of {m['cases']} cases ({m['failed']} failed) -> {out}; "
            f"this run {m['cases_run']} cases in {m['wall_time_s']:.1f} s "
            f"({rate:.1f} cases/s, {m['workers']} workers, {m['engine']}); "
            f"stick-slip (SSI >= 0.5) in {sticking} of {len(ssi)}"
            if rate is not None else f"{m['cases_done']} of {m['cases']} cases -> {out}")
