"""The physics core's one exception type."""


class ConfigError(ValueError):
    """A bad parameter; ``str()`` is one line naming it, ``.name`` is the parameter."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.name = name
