"""Who is writing a bag file: the advisory ``flock`` a :class:`BagWriter` holds on each MCAP
file while it is open. The kernel drops the lock when the writer closes the file or its
process dies (even by ``kill -9``), so a file nobody holds is safe to repair at once.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

__all__ = ["hold", "holder"]


def hold(fd: int) -> None:
    """Take the writer's exclusive lock on an open file (new files only: never blocks)."""
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)


def holder(path: Path) -> str | None:
    """None if no process holds the writer's lock on ``path``; else who does, as text
    (``process 1234 (recorder)`` where /proc/locks tells, else ``another process``)."""
    with open(path, "rb") as f:
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return _describe(path)
        fcntl.flock(f.fileno(), fcntl.LOCK_UN)
    return None


def _describe(path: Path) -> str:
    st = path.stat()
    key = f"{os.major(st.st_dev):02x}:{os.minor(st.st_dev):02x}:{st.st_ino}"
    try:
        lines = Path("/proc/locks").read_text().splitlines()
    except OSError:
        return "another process"
    for line in lines:
        fields = line.split()
        if len(fields) > 5 and fields[1] == "FLOCK" and fields[5] == key:
            pid = fields[4]
            try:
                name = _program(pid)
            except OSError:
                return f"process {pid}"
            return f"process {pid} ({name})"
    return "another process"


def _program(pid: str) -> str:
    """The process's program name: the kernel's ``comm`` (cut to 15 characters, as for
    ``drill-sim-recorder``), completed from the command line's argument that it begins."""
    comm = Path(f"/proc/{pid}/comm").read_text().strip()
    args = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0")
    return next((Path(a).name for a in args if Path(a).name.startswith(comm)), comm)
