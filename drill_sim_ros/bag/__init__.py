"""rosbag2-compatible MCAP bag I/O in pure Python (no rclpy).

Submodules:

- :mod:`.msgdefs` message definitions (``ros2msg`` schema text) and RIHS01 type hashes
- :mod:`.cdr` hand-written CDR encoders for the few message types the simulator publishes
- :mod:`.qos` QoS profiles as plain dicts, in rosbag2 metadata (version 9) form
- :mod:`.records` MCAP records: the ``Opcode`` enum and one pack/parse pair per record type
- :mod:`.writer` :class:`BagWriter`, a fast streaming MCAP writer with rosbag2 metadata
- :mod:`.scanner` ``scan_mcap``: one MCAP file's schemas, channels and chunks, via its
  summary or, for a truncated file, record by record
- :mod:`.reader` :class:`BagReader`: a bag's files, topics and messages in log-time order
- :mod:`.api` ``info``/``format_info``/``reindex`` (what ``ros2 bag info|reindex`` do)

Why our own writer and reader rather than the ``mcap`` library's (measured here): our
:class:`BagWriter` writes a Float64 message in about 0.65 us against 3.4 us for
``mcap.writer.Writer`` (5x, zstd chunks of 768 KiB), which makes ``drill-sim simulate`` with a
100 Hz bag 2.4x faster end to end. And ``mcap.reader`` raises on a file without a footer (a
recorder killed with ``kill -9``), where :class:`BagReader` reads every complete chunk and
warns. The library is still used where speed does not matter: ``reindex`` checks the files it
repairs with it, and the tests check our files with it.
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
