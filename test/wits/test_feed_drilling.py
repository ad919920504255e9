"""The WITS feed's surface WOB (0116) on a simulated run: the vertical preset with its
surface sensors, the auto-driller holding 60 kN on the hook load from off bottom; the
feed gets the exact outputs and every surface reading, and builds a frame each second.
At steady drilling the mean of 0116 over the frames is the bit's exact WOB within 1 %,
with and without the hook load's noise, for the surface and the exact hook load."""

import functools
from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.control import closed_loop
from drill_sim_ros.control.tuning import load_rig_config
from drill_sim_ros.physics import AXIAL_COLUMN as C
from drill_sim_ros.wits import Feed
from drill_sim_ros.wits.feed import EXACT_CHANNELS

from .wits0 import Decoder

PRESET = Path(__file__).resolve().parents[2] / "config" / "drilling_vertical.yaml"
SECONDS, FRAMES = 200, 100  # s of the run, and the frames at its end (one a second)


@functools.cache
def run(noise):
    """The run's rows (10 Hz) and the instruments' readings."""
    changes = {"sensors.enabled": True}
    if not noise:
        changes["sensors.hook_load.noise"] = 0.0
    readings = []
    rows = closed_loop(float(SECONDS), {
        "mode": "constant", "setpoint": 12.0, "hoist_mode": "autodriller",
        "wob_setpoint": 60.0e3, "wob_source": "hook_load", "measurements": "surface",
        "control_rate_hz": 10.0}, load_rig_config(str(PRESET)).with_updates(changes),
        every=100, readings=readings)
    return rows, readings


@pytest.mark.parametrize("source", ["surface", "exact"])
@pytest.mark.parametrize("noise", [False, True], ids=["no noise", "noise"])
def test_the_mean_surface_wob_over_the_frames_is_the_bits(noise, source):
    rows, readings = run(noise)
    feed = Feed("si", source)
    decoder = Decoder()
    sent, exact = [], []
    taken = 0
    for second in range(1, SECONDS + 1):
        row = rows[np.searchsorted(rows[:, 0], second - 1e-9)]
        for name in EXACT_CHANNELS:
            if name in C:  # no hydraulics on this rig
                feed.take_exact(name, float(row[C[name]]))
        while taken < len(readings) and readings[taken][0] <= second + 1e-9:
            _, topic, value = readings[taken]
            if topic.startswith("surface/"):
                feed.take_surface(topic.removeprefix("surface/"), value)
            taken += 1
        (frame,) = decoder.feed(feed.frame(float(second)))
        if second > SECONDS - FRAMES:
            sent.append(float(frame["0116"]))
            exact.append(row[C["wob"]])
    assert min(exact) > 20.0e3  # on bottom, drilling
    assert np.mean(sent) == pytest.approx(np.mean(exact), rel=0.01)
