"""rosbag2-compatible MCAP bag I/O in pure Python (no rclpy).

Submodules:

- :mod:`.msgdefs` message definitions (``ros2msg`` schema text) and RIHS01 type hashes
- :mod:`.cdr` hand-written CDR encoders/decoders for the few message types the simulator uses
- :mod:`.qos` QoS profiles as plain dicts, in rosbag2 metadata (version 9) form
- :mod:`.writer` :class:`BagWriter`, a fast streaming MCAP writer with rosbag2 metadata
- :mod:`.reader` :class:`BagReader`, tolerant of truncated files
- :mod:`.api` ``info``/``format_info``/``reindex`` (what ``ros2 bag info|reindex`` do)
"""

from __future__ import annotations

from .errors import BagError, CdrError, UnknownMessageTypeError

__all__ = ["BagError", "BagReader", "BagWriter", "CdrError", "UnknownMessageTypeError"]


def __getattr__(name: str):  # lazy re-exports keep `import drill_sim_ros.bag` cheap
    if name == "BagWriter":
        from .writer import BagWriter

        return BagWriter
    if name == "BagReader":
        from .reader import BagReader

        return BagReader
    raise AttributeError(name)
