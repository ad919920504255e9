"""A fixed hand-written policy for the policy node's tests: impedance-matched damping on
the observation of StickSlip-v0 (history 10), a = -(τ[-1] - mean τ)/Z - 0.5 (ω[-1] -
ω[-2]), with Z = 409.4 N·m·s/rad (the paper case's sqrt(C J_bit))."""

import numpy as np

HISTORY = 10
IMPEDANCE = 409.4


def damping(observation: np.ndarray) -> np.ndarray:
    """The action, rad/s, from a float32 observation."""
    obs = np.asarray(observation, dtype=float)
    torque, mean = obs[HISTORY - 1], obs[2 * HISTORY]
    speed = obs[HISTORY: 2 * HISTORY]
    return np.array([-(torque - mean) / IMPEDANCE - 0.5 * (speed[-1] - speed[-2])])


def broken(observation: np.ndarray) -> str:
    """A policy whose action is not a number."""
    return "faster"
