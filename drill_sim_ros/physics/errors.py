"""The physics core's one exception type: a bad parameter (see :mod:`drill_sim_ros.paramspec`)."""

from ..paramspec import ConfigError

__all__ = ["ConfigError"]
