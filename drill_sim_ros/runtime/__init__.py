"""The simulated rig as a library object, free of ROS: :class:`Rig` steps, pauses, resets
and reconfigures one rig and reports its outputs and counters. The rig node, the simulation
services and ``drill-sim simulate`` drive it; docs/runtime.md describes the API."""

from .rig import COMMAND_LIMITS, PREPARE_WAIT_S, Answer, Reading, Rig, StaleError

__all__ = ["COMMAND_LIMITS", "PREPARE_WAIT_S", "Answer", "Reading", "Rig", "StaleError"]
