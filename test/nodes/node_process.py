"""An installed node executable run as a process, its combined output in a log file.

The installed console script runs when this environment has one (a fresh ``make venv``),
else the same ``main`` as ``python -m drill_sim_ros.nodes.<name>``.
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from drill_sim_ros.nodes.start import pip_name

TIMEOUT = 60.0  # s: waiting for a line, or for the process to exit


def command(name: str) -> list[str]:
    """How to start the node executable ``name``."""
    installed = Path(sys.executable).parent / pip_name(name)
    if installed.exists():
        return [str(installed)]
    return [sys.executable, "-m", f"drill_sim_ros.nodes.{name}"]


class NodeProcess:
    """The executable ``name`` with ``-p`` parameters; ``wait_for`` reads its log."""

    def __init__(self, name: str, tmp_path: Path, *params: str) -> None:
        self.log = tmp_path / f"{name}-{time.monotonic_ns()}.log"
        self._file = self.log.open("w")
        args = [*command(name), "--ros-args"] + [a for p in params for a in ("-p", p)]
        self.proc = subprocess.Popen(args, stdout=self._file, stderr=subprocess.STDOUT)

    def text(self) -> str:
        return self.log.read_text()

    def wait_for(self, pattern: str) -> re.Match | None:
        """The first match of ``pattern`` in the log within TIMEOUT, or None (also once the
        process has exited without it)."""
        deadline = time.monotonic() + TIMEOUT
        while time.monotonic() < deadline:
            found = re.search(pattern, self.text())
            if found or self.proc.poll() is not None:
                return found
            time.sleep(0.05)
        return None

    def finish(self, sig=signal.SIGINT) -> int:
        """Send ``sig`` (None: none) and return the exit status; killed after TIMEOUT."""
        if sig is not None and self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()
        finally:
            self._file.close()

    def close(self) -> None:
        self.finish(signal.SIGKILL)
