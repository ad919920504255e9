"""Stick-slip metrics over a window of samples.

SSI = (max - min) / (2 · mean) of the bit speed (the industry convention; some codes omit
the 2). Stick fraction is the share of samples with the bit stuck. The period is the median
time between successive upward crossings of the mean bit speed (one per stick-slip cycle).
"""

from __future__ import annotations

import math

import numpy as np


def stick_slip_index(bit_speed: np.ndarray) -> float:
    """(max - min) / (2·mean) of bit speed; NaN if the mean speed is not positive.

    >>> stick_slip_index(np.array([0.0, 0.0, 120.0, 80.0]))  # stuck, then 2.4x of 50 rad/s
    1.2
    """
    mean = float(np.mean(bit_speed))
    if mean <= 0.0:
        return math.nan
    return float((np.max(bit_speed) - np.min(bit_speed)) / (2.0 * mean))


def stick_fraction(stuck: np.ndarray) -> float:
    """Share of samples (0..1) where the bit is stuck."""
    return float(np.mean(np.asarray(stuck) > 0.5))


def period(time: np.ndarray, bit_speed: np.ndarray) -> float:
    """Median interval between upward crossings of the mean bit speed, s (NaN if < 2)."""
    level = float(np.mean(bit_speed))
    below = bit_speed[:-1] < level
    up = np.nonzero(below & (bit_speed[1:] >= level))[0]
    if len(up) < 2:
        return math.nan
    frac = (level - bit_speed[up]) / (bit_speed[up + 1] - bit_speed[up])
    crossings = time[up] + frac * (time[up + 1] - time[up])
    return float(np.median(np.diff(crossings)))


def summarize(time: np.ndarray, bit_speed: np.ndarray, top_drive_speed: np.ndarray,
              stuck: np.ndarray) -> dict[str, float]:
    """All metrics of one window, SI units; NaN where undefined."""
    mean_td = float(np.mean(top_drive_speed))
    peak = float(np.max(bit_speed))
    return {
        "window_start_s": float(time[0]),
        "window_end_s": float(time[-1]),
        "stick_slip_index": stick_slip_index(bit_speed),
        "stick_fraction": stick_fraction(stuck),
        "peak_bit_speed_rad_s": peak,
        "peak_over_top_drive_speed": peak / mean_td if mean_td != 0.0 else math.nan,
        "period_s": period(time, bit_speed),
        "mean_bit_speed_rad_s": float(np.mean(bit_speed)),
        "mean_top_drive_speed_rad_s": mean_td,
        "min_bit_speed_rad_s": float(np.min(bit_speed)),
    }
