"""Offline closed loop: a ``Controller`` driving a ``RigModel`` directly (no ROS).

The controller sees the rig's outputs every ``every`` physics steps (10 ms at the paper's
1 kHz by default, the node's 100 Hz), as it would over topics, and its command holds until
the next update. With ``measurements: surface`` it sees the rig's instruments instead: the
instruments' readings up to each update (``sensors.enabled`` on the rig), through the
same ``SurfaceEstimator`` as the controller node.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..physics import AXIAL_COLUMN, HYDRAULIC_COLUMN, Commands, RigConfig, RigModel
from ..physics.instruments import Instruments
from .controller import Controller, Settings
from .laws import Measurements
from .measurements import SurfaceEstimator

__all__ = ["closed_loop"]

DRILLING = ("hook_load", "wob", "rop", "block_speed")  # the auto-driller's measurements


def closed_loop(duration: float, settings: Mapping[str, Any] | None = None,
                config: RigConfig | None = None, every: int = 10,
                schedule: Sequence[tuple[float, Mapping[str, Any]]] = (),
                model: RigModel | None = None,
                pressure: Callable[[np.ndarray], float] | None = None,
                readings: list[tuple[float, str, float]] | None = None) -> np.ndarray:
    """Run ``duration`` s of rig and controller; return the rig's rows (OUTPUT_FIELDS, and
    AXIAL_FIELDS with axial dynamics) at each control update, plus a column with the speed
    command in force after it (and, with axial dynamics, one with the block speed command:
    the auto-driller's with ``hoist_mode: autodriller``).

    ``settings`` are controller parameters; ``schedule`` lists (time s, parameter changes)
    applied at the first update at or after each time (e.g. a switch to ``ztorque``).
    ``model``, if given, is a rig already at its start state (``config`` is then unused).
    The controller's ``standpipe_pressure`` (Pa) is the rig's where its rows carry one,
    else ``pressure(row)`` if given (a stand-in model of the pumps), else unmeasured.
    ``readings``, if given, collects the instruments' readings (time s, topic, value) the
    controller took with ``measurements: surface``.
    """
    model = model or RigModel(config or RigConfig.from_params())
    ctl = Controller(Settings.from_values(settings))
    pending = sorted(schedule, key=lambda item: item[0])
    dt = model.dt * every
    n = round(duration / dt)
    axial = model.config.axial is not None
    rows = np.empty((n, model.width + (2 if axial else 1)))
    out = np.array(model.outputs())
    instruments = estimator = None
    if ctl.settings["measurements"] == "surface":
        if model.config.sensors is None:
            raise ValueError("measurements surface needs sensors.enabled: true on the rig")
        instruments = Instruments(model.config)
        instruments.start(out, model.step_count)
        estimator = SurfaceEstimator(ctl.settings["surface.speed_window"],
                                     ctl.settings["surface.on_bottom_wob"])
    for k in range(n):
        t = float(out[0])  # time
        while pending and pending[0][0] <= t + 1e-9:
            ctl.configure(Settings.from_values(pending.pop(0)[1], base=ctl.settings))
        if instruments is None:
            meas = _measurements(out, axial, pressure)
        else:
            taken = instruments.take(t)
            for stamp, topic, value in taken:
                estimator.on_message(topic, stamp, value)
            if readings is not None:
                readings.extend(taken)
            meas = estimator.measurements()
        cmd = ctl.update(t, meas)
        block = ctl.update_hoist(t, meas) if axial else None
        model.command(Commands(speed_setpoint=cmd, block_speed=block))
        out = (model.run(every, every=every) if instruments is None
               else instruments.run(model, every, every))[-1]
        rows[k, : model.width] = out
        rows[k, model.width] = cmd
        if axial:
            rows[k, -1] = model.block_speed_command
    return rows


def _measurements(row: np.ndarray, axial: bool,
                  pressure: Callable[[np.ndarray], float] | None = None) -> Measurements:
    """What a surface controller sees of an output row (with the drilling fields if
    ``axial``, and the standpipe pressure of the row or of ``pressure``)."""
    col = AXIAL_COLUMN
    drilling = {name: float(row[col[name]]) for name in DRILLING} if axial else {}
    spp = HYDRAULIC_COLUMN["standpipe_pressure"]
    if axial and len(row) > spp:  # a row with hydraulics
        drilling["standpipe_pressure"] = float(row[spp])
    elif pressure is not None:
        drilling["standpipe_pressure"] = float(pressure(row))
    return Measurements(string_torque=float(row[col["string_torque"]]),
                        top_drive_speed=float(row[col["top_drive_speed"]]),
                        motor_torque=float(row[col["motor_torque"]]), **drilling)
