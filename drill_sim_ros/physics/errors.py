"""The physics core's exceptions: a bad parameter (see :mod:`drill_sim_ros.paramspec`) and a
state that stopped being finite."""

from ..paramspec import ConfigError

__all__ = ["ConfigError", "StateError"]


class StateError(RuntimeError):
    """The simulated state stopped being finite; the model keeps the last finite state and
    refuses to step until ``reset`` or ``apply``. ``str()`` is one line."""
