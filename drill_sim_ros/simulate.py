"""Offline batch simulation: run a rig (:class:`drill_sim_ros.runtime.Rig`) for a duration,
stream its outputs into a rosbag2 bag, and keep just enough in memory for the summary
metrics and the figure.

Memory does not grow with the run's length: rows go to the bag chunk by chunk, the metrics
window is a bounded tail, and the figure's data is decimated by doubling strides.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import catalogue
from .bag import cdr, msgdefs
from .bag.qos import publisher_profile
from .catalogue import whole_steps
from .physics import AXIAL_COLUMN, COLUMN, HYDRAULIC_COLUMN, RigConfig
from .physics.batch import drilling_metrics, window_samples
from .physics.errors import ConfigError
from .physics.metrics import summarize
from .runtime import Rig

if TYPE_CHECKING:
    from tqdm import tqdm

NS = 1_000_000_000


class OutputBag:
    """Writes output rows as the rig's topics (``/bit_speed`` ... ``/joint_states``)."""

    def __init__(self, path: str | Path, compression: str = "zstd", axial: bool = False,
                 hydraulics: bool = False, motor: bool = False,
                 instruments: tuple[str, ...] = ()) -> None:
        """``axial``: the rows carry AXIAL_FIELDS too; record the drilling topics;
        ``hydraulics`` (and ``motor``): they carry HYDRAULIC_FIELDS, record the pumps' (and
        the motor's) topics and the motor's joint; ``instruments``: the instruments' Float64
        topics (relative names, ``instruments.instrument_topics``)."""
        from .bag.writer import BagWriter

        # Definitions and hashes first (drill_sim_ros carries both, see bag.msgdefs): an
        # install without them fails before the bag exists.
        float64, joint_state = ({"message_definition": msgdefs.message_definition(t),
                                 "type_description_hash": msgdefs.type_hash(t)}
                                for t in (catalogue.FLOAT64, catalogue.JOINT_STATE))
        self.writer = BagWriter(path, compression=compression)
        qos = [publisher_profile(catalogue.OUTPUT_QOS.depth)]
        col = HYDRAULIC_COLUMN if hydraulics else AXIAL_COLUMN if axial else COLUMN
        self._scalars = [("/" + name, col[field]) for name, field
                         in catalogue.scalar_topics(axial, hydraulics, motor).items()]
        for name, _ in self._scalars:
            self.writer.add_topic(name, catalogue.FLOAT64, qos, **float64)
        self.writer.add_topic("/joint_states", catalogue.JOINT_STATE, qos, **joint_state)
        for name in instruments:
            self.writer.add_topic("/" + name, catalogue.FLOAT64, qos, **float64)
        self._names, position, velocity, effort = catalogue.joints(axial, motor)
        self._pos = [col[f] for f in position]
        self._vel = [col[f] for f in velocity]
        self._eff = [col[f] for f in effort]
        self.messages = 0

    def write_rows(self, rows: np.ndarray) -> None:
        """One message per topic per row, stamped (log, publish and header) with sim time."""
        write, f64, js = self.writer.write, cdr.encode_float64, cdr.encode_joint_state
        names = self._names
        stamps = np.rint(rows[:, 0] * NS).astype(np.int64).tolist()
        scalars = [(topic, rows[:, column].tolist()) for topic, column in self._scalars]
        pos = rows[:, self._pos].tolist()
        vel = rows[:, self._vel].tolist()
        eff = rows[:, self._eff].tolist()
        for i, stamp in enumerate(stamps):
            for topic, values in scalars:
                write(topic, f64(values[i]), stamp, stamp)
            sec, nanosec = divmod(stamp, NS)
            write("/joint_states", js(sec, nanosec, "", names, pos[i], vel[i], eff[i]),
                  stamp, stamp)
        self.messages += len(rows) * (len(self._scalars) + 1)

    def write_readings(self, readings: list[tuple[float, str, float]]) -> None:
        """The instruments' messages (time s, relative topic, value), stamped with their
        time."""
        write, f64 = self.writer.write, cdr.encode_float64
        for t, topic, value in readings:
            stamp = round(t * NS)
            write("/" + topic, f64(value), stamp, stamp)
        self.messages += len(readings)

    def close(self) -> None:
        """Finish the bag (summary, metadata.yaml)."""
        self.writer.close()


@dataclass
class _Tail:
    """The last ``size`` rows."""

    size: int
    chunks: list[np.ndarray] = field(default_factory=list)
    count: int = 0

    def add(self, rows: np.ndarray) -> None:
        self.chunks.append(rows)
        self.count += len(rows)
        while self.chunks and self.count - len(self.chunks[0]) >= self.size:
            self.count -= len(self.chunks.pop(0))

    def rows(self) -> np.ndarray:
        return np.concatenate(self.chunks)[-self.size:]


@dataclass
class _Decimated:
    """At most ``2 * cap`` rows of the whole run, every ``stride``-th row."""

    cap: int
    stride: int = 1
    seen: int = 0
    chunks: list[np.ndarray] = field(default_factory=list)
    count: int = 0

    def add(self, rows: np.ndarray) -> None:
        first = (-self.seen) % self.stride
        kept = rows[first::self.stride]
        self.seen += len(rows)
        self.chunks.append(kept)
        self.count += len(kept)
        if self.count > 2 * self.cap:
            merged = np.concatenate(self.chunks)[::2]
            self.stride *= 2
            self.chunks, self.count = [merged], len(merged)

    def rows(self) -> np.ndarray:
        return np.concatenate(self.chunks)


@dataclass
class SimulationResult:
    """What a run produced: metrics, figure data, timing."""

    summary: dict[str, Any]
    plot_rows: np.ndarray
    tail_rows: np.ndarray


def record_stride(config: RigConfig, record_rate: float) -> int:
    """Physics steps per recorded row; the record rate must divide rate_hz."""
    rate = config.rate_hz
    if not (math.isfinite(record_rate) and 0.0 < record_rate <= rate):
        raise ConfigError("--record-rate", f"must be in (0, rate_hz = {rate:g}] Hz, "
                                           f"got {record_rate:g}")
    return whole_steps("--record-rate", record_rate, rate)


def simulate(config: RigConfig, duration: float, record_rate: float = 100.0,
             bag: OutputBag | None = None, window: float = 30.0,
             progress: tqdm | None = None, plot_points: int = 20000) -> SimulationResult:
    """Run ``duration`` s of sim time from rest; rows at ``record_rate`` Hz (plus t = 0).

    The metrics cover the last ``window`` seconds (at most the second half of the run);
    ``progress`` (a tqdm bar over ``duration``) advances in seconds of sim time.
    """
    if not (math.isfinite(duration) and duration > 0.0):
        raise ConfigError("--duration", f"must be a positive number of seconds, got {duration}")
    every = record_stride(config, record_rate)
    rig = Rig(config)
    total = round(duration * config.rate_hz)
    tail = _Tail(size=window_samples(duration, window, record_rate))
    decimated = _Decimated(cap=plot_points)
    first = np.array([rig.outputs()])
    chunk = every * max(1, round(config.rate_hz / every))  # ~1 s of sim time
    start = time.perf_counter()
    for rows in _chunks(rig, total, chunk, every, first):
        if bag is not None:
            bag.write_rows(rows)
            bag.write_readings(rig.readings())
        tail.add(rows)
        decimated.add(rows)
        if progress is not None:
            progress.update(rig.time - progress.n)
    wall = time.perf_counter() - start
    if progress is not None:
        progress.close()
    tail_rows = tail.rows()
    col = COLUMN
    metrics = summarize(tail_rows[:, col["time"]], tail_rows[:, col["bit_speed"]],
                        tail_rows[:, col["top_drive_speed"]], tail_rows[:, col["stuck"]])
    if config.axial is not None:
        metrics.update(drilling_metrics(tail_rows))
    summary = {
        "duration_s": rig.time,
        "steps": rig.step_count,
        "rate_hz": config.rate_hz,
        "record_rate_hz": record_rate,
        "substeps_per_step": rig.model.nsub,
        "wall_time_s": wall,
        "real_time_factor": rig.time / wall if wall > 0 else math.inf,
        "messages": bag.messages if bag is not None else 0,
        "metrics": metrics,
        "model": {**config.chain.as_dict(),
                  "static_torque": config.friction.torques()[0],
                  "coulomb_torque": config.friction.torques()[1],
                  "drive_mode": config.drive.mode,
                  "speed_setpoint": config.values["drive.speed_setpoint"]},
    }
    return SimulationResult(summary=summary, plot_rows=decimated.rows(), tail_rows=tail_rows)


def _chunks(rig: Rig, total: int, chunk: int, every: int, first: np.ndarray):
    yield first
    done = 0
    while done < total:
        n = min(chunk, total - done)
        rows = rig.run(n, every)
        done += n
        if len(rows):
            yield rows

