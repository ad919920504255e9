"""Offline closed loop: a ``Controller`` driving a ``RigModel`` directly (no ROS).

The controller sees the rig's outputs every ``every`` physics steps (10 ms at the paper's
1 kHz by default, the node's 100 Hz), as it would over topics, and its command holds until
the next update.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..physics import COLUMN, Commands, RigConfig, RigModel
from .controller import Controller, Settings
from .laws import Measurements

__all__ = ["closed_loop"]


def closed_loop(duration: float, settings: Mapping[str, Any] | None = None,
                config: RigConfig | None = None, every: int = 10,
                schedule: Sequence[tuple[float, Mapping[str, Any]]] = (),
                model: RigModel | None = None) -> np.ndarray:
    """Run ``duration`` s of rig and controller; return the rig's rows (OUTPUT_FIELDS) at
    each control update, plus a last column with the speed command in force after it.

    ``settings`` are controller parameters; ``schedule`` lists (time s, parameter changes)
    applied at the first update at or after each time (e.g. a switch to ``ztorque``).
    ``model``, if given, is a rig already at its start state (``config`` is then unused).
    """
    model = model or RigModel(config or RigConfig.from_params())
    ctl = Controller(Settings.from_values(settings))
    pending = sorted(schedule, key=lambda item: item[0])
    dt = model.dt * every
    n = round(duration / dt)
    rows = np.empty((n, len(COLUMN) + 1))
    out = model.outputs()
    for k in range(n):
        t = out[COLUMN["time"]]
        while pending and pending[0][0] <= t + 1e-9:
            ctl.configure(Settings.from_values(pending.pop(0)[1], base=ctl.settings))
        meas = Measurements(string_torque=float(out[COLUMN["string_torque"]]),
                            top_drive_speed=float(out[COLUMN["top_drive_speed"]]),
                            motor_torque=float(out[COLUMN["motor_torque"]]))
        cmd = ctl.update(float(t), meas)
        model.command(Commands(speed_setpoint=cmd))
        out = model.run(every, every=every)[-1]
        rows[k, :-1] = out
        rows[k, -1] = cmd
    return rows
